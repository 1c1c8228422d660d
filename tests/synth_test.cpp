// Synthetic encounter generator: camera geometry and true homographies, object boxes and
// ranges, determinism, the bundled scenario library, and scenario-file validation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/io/mot_io.hpp"
#include "core/synth/ground_texture.hpp"
#include "core/synth/renderer.hpp"
#include "core/synth/scenario.hpp"
#include "tests/test_support.hpp"

namespace {

using aw::synth::FrameTruth;
using aw::synth::Scenario;
using aw::synth::SceneRenderer;
using nlohmann::json;

// A small, fast scene: 320x240, banked turn with turbulence, no noise/blur/haze by default.
json SmallScene() {
  return json::parse(R"({
    "seed": 5, "width_px": 320, "height_px": 240, "fps": 30, "duration_s": 1.5,
    "camera": {"hfov_deg": 60,
               "path": {"kind": "circle", "center_m": [0, 0], "radius_m": 200, "altitude_m": 120,
                        "speed_mps": 20, "clockwise": true},
               "mount": {"pitch_deg": -35},
               "jitter": {"roll_deg": 0.8, "pitch_deg": 0.5, "yaw_deg": 0.4}},
    "ground": {"size_px": 512, "m_per_px": 0.5},
    "sky": {"visibility_m": 1000000},
    "imaging": {"noise_sigma": 0, "blur_exposure": 0}
  })");
}

Scenario Parse(const json& j) {
  return aw::synth::ParseScenario(j, "test.json");
}

// Camera looking steeply down at low altitude, straight flight: large, sharp ground texels.
json DownScene() {
  json j = SmallScene();
  j["camera"]["path"] = json::parse(
      R"({"kind": "straight", "start_m": [30, -64, 60], "heading_deg": 10, "speed_mps": 10})");
  j["camera"]["mount"] = json::parse(R"({"pitch_deg": -60})");
  return j;
}

TEST(SynthCamera, GroundHomographyMatchesPointProjection) {
  const Scenario sc = Parse(SmallScene());
  SceneRenderer r(sc, aw::synth::MakeProceduralGround(sc.ground, 1));
  for (int i : {0, 17, 44}) {
    const double t = r.TimeOfFrame(i);
    const aw::synth::CameraPose pose = r.PoseAt(t);
    const Eigen::Matrix3d h = r.ImageFromGroundAt(t);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(30, -250, 0), Eigen::Vector3d(-80, -150, 0)}) {
      Eigen::Vector2d px;
      if (!aw::synth::ProjectPoint(r.intrinsics(), pose, p, &px)) continue;
      const Eigen::Vector2d hp = aw::synth::ApplyHomography(h, p.head<2>());
      EXPECT_LT((hp - px).norm(), 1e-6);
    }
  }
}

TEST(SynthCamera, BankedTurnTiltsTheHorizonTheRightWay) {
  // Clockwise (right) turn, right wing down: the horizon's right end rises in the image.
  json j = SmallScene();
  j["camera"]["jitter"] = json::object();
  j["camera"]["mount"]["pitch_deg"] = 0;
  j["camera"]["path"]["radius_m"] = 40;
  j["camera"]["path"]["speed_mps"] = 15;
  const Scenario sc = Parse(j);
  SceneRenderer r(sc, aw::synth::MakeProceduralGround(sc.ground, 1));
  const aw::synth::CameraPose pose = r.PoseAt(0);
  // Far points on the horizon left and right of the view direction.
  const Eigen::Vector3d fwd = pose.world_from_cam.col(2);
  const Eigen::Vector3d right = pose.world_from_cam.col(0);
  const Eigen::Vector3d f(fwd.x(), fwd.y(), 0), rt(right.x(), right.y(), 0);
  Eigen::Vector2d pl, pr;
  ASSERT_TRUE(aw::synth::ProjectPoint(
      r.intrinsics(), pose, pose.position_m + 1e5 * (f.normalized() - 0.3 * rt.normalized()), &pl));
  ASSERT_TRUE(aw::synth::ProjectPoint(
      r.intrinsics(), pose, pose.position_m + 1e5 * (f.normalized() + 0.3 * rt.normalized()), &pr));
  EXPECT_LT(pr.y(), pl.y() - 5);  // right end higher (smaller row)
}

// Where the ground is: a level camera pitched 10 deg down, no shake. The horizon lies f tan 10
// deg above the centre row; the textured ground starts where the haze leaves half the texture's
// contrast, i.e. at depression asin(z / d) with d = -visibility ln 0.5; an object high above the
// horizon is seen against sky, a car near the camera against textured ground.
TEST(SynthTruth, HorizonTexturedRegionAndObjectBackground) {
  json j = SmallScene();
  j["camera"]["path"] = json::parse(
      R"({"kind": "straight", "start_m": [0, 0, 200], "heading_deg": 0, "speed_mps": 20})");
  j["camera"]["mount"] = json::parse(R"({"pitch_deg": -10})");
  j["camera"]["jitter"] = json::parse(R"({"roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0})");
  j["sky"]["visibility_m"] = 4000;
  j["objects"] = json::parse(R"([
    {"id": 1, "model": "fixed_wing", "span_m": 10,
     "trajectory": {"kind": "arc", "range_m": 500, "elevation_deg": 8, "bearing_deg": 0}},
    {"id": 2, "model": "car", "span_m": 5,
     "trajectory": {"kind": "ground", "start_m": [700, 0], "heading_deg": 90, "speed_mps": 0}}])");
  const Scenario sc = Parse(j);
  SceneRenderer r(sc, aw::synth::MakeProceduralGround(sc.ground, 1));
  const aw::synth::FrameTruth t = r.Truth(3);
  const aw::synth::Intrinsics& in = r.intrinsics();
  const double horizon = in.cy_px - in.fy_px * std::tan(10 * M_PI / 180);
  EXPECT_NEAR(t.horizon_left_y_px, horizon, 1e-6);
  EXPECT_NEAR(t.horizon_right_y_px, horizon, 1e-6);
  const double dep = std::asin(200 / (-4000 * std::log(aw::synth::kTexturedMinContrast)));
  const double top = in.cy_px + in.fy_px * std::tan(dep - 10 * M_PI / 180);
  ASSERT_EQ(t.textured_top_y_px.size(), static_cast<size_t>(aw::synth::kGroundProfileColumns));
  // The centre column (x = cx): the first whole row at or below the boundary.
  EXPECT_EQ(t.textured_top_y_px[4], std::ceil(top));
  // Off-centre columns look at farther ground at the same row: their boundary is lower.
  EXPECT_GE(t.textured_top_y_px[0], t.textured_top_y_px[4]);
  EXPECT_EQ(t.textured_top_y_px[0], t.textured_top_y_px[8]);  // symmetric
  // Shares: ground below the horizon, textured below the boundary (within a 4 px grid).
  EXPECT_NEAR(t.ground_fraction, 1 - (horizon + 0.5) / in.height_px, 0.02);
  EXPECT_LT(t.textured_fraction, t.ground_fraction);
  EXPECT_NEAR(t.textured_fraction, 1 - (top + 0.5) / in.height_px, 0.03);
  ASSERT_EQ(t.objects.size(), 2u);
  ASSERT_TRUE(t.objects[0].visible);
  EXPECT_LT(t.objects[0].y_px + t.objects[0].h_px, horizon);
  EXPECT_EQ(t.objects[0].ground_share, 0.0);
  ASSERT_TRUE(t.objects[1].visible);
  EXPECT_GT(t.objects[1].y_px, top);
  EXPECT_EQ(t.objects[1].ground_share, 1.0);
}

// The CLI's gt_frames.csv homographies, chained, carry a ground point exactly where the camera
// projects it.
TEST(SynthClip, ChainedTrueHomographiesFollowAGroundPoint) {
  aw::test::TempDir tmp("synth-chain");
  const std::string scen = tmp / "chain.json";
  aw::WriteFileAtomic(scen, SmallScene().dump());
  const auto res = aw::test::RunAerowatch("synth " + aw::test::ShellQuote(scen) + " --out " +
                                          aw::test::ShellQuote(tmp / "out") + " --frames 40");
  ASSERT_EQ(res.exit_code, 0) << res.output;
  for (const char* f : {"clip.mp4", "gt.csv", "gt_objects.json", "gt_frames.csv", "info.json"})
    EXPECT_TRUE(std::filesystem::exists(tmp / ("out/" + std::string(f)))) << f;

  std::ifstream in(tmp / "out/gt_frames.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("frame,time_s,h00,h01,h02,h10,h11,h12,h20,h21,h22", 0), 0u) << line;
  std::vector<Eigen::Matrix3d> hs;
  while (std::getline(in, line)) {
    const auto f = aw::test::SplitCsvLine(line);
    ASSERT_GE(f.size(), 11u);
    EXPECT_EQ(std::stoi(f[0]), static_cast<int>(hs.size()) + 1);
    Eigen::Matrix3d h;
    for (int k = 0; k < 9; ++k) h(k / 3, k % 3) = std::stod(f[2 + k]);
    hs.push_back(h);
  }
  ASSERT_EQ(hs.size(), 40u);
  EXPECT_LT((hs[0] - Eigen::Matrix3d::Identity()).norm(), 1e-12);

  const Scenario sc = Parse(SmallScene());
  SceneRenderer r(sc, aw::synth::MakeProceduralGround(sc.ground, 1));
  // The ground point under the image centre at frame 0.
  const aw::synth::CameraPose p0 = r.PoseAt(0);
  const Eigen::Vector3d ray = p0.world_from_cam.col(2);
  const Eigen::Vector3d g = p0.position_m + ray * (-p0.position_m.z() / ray.z());
  Eigen::Vector2d chained;
  ASSERT_TRUE(aw::synth::ProjectPoint(r.intrinsics(), p0, g, &chained));
  double max_err = 0;
  for (int i = 1; i < 40; ++i) {
    chained = aw::synth::ApplyHomography(hs[static_cast<size_t>(i)], chained);
    Eigen::Vector2d truth;
    ASSERT_TRUE(aw::synth::ProjectPoint(r.intrinsics(), r.PoseAt(r.TimeOfFrame(i)), g, &truth));
    max_err = std::max(max_err, (chained - truth).norm());
  }
  EXPECT_LT(max_err, 0.05);
  // The camera really moved (the point travelled), so the check is not trivial.
  Eigen::Vector2d first, last;
  aw::synth::ProjectPoint(r.intrinsics(), p0, g, &first);
  aw::synth::ProjectPoint(r.intrinsics(), r.PoseAt(r.TimeOfFrame(39)), g, &last);
  EXPECT_GT((last - first).norm(), 10.0);
}

// A marker painted on the ground texture appears in the rendered image where the camera
// projects its ground point.
TEST(SynthRender, PaintedGroundMarkerAppearsWhereProjected) {
  const Scenario sc = Parse(DownScene());
  cv::Mat tex = aw::synth::MakeProceduralGround(sc.ground, 3);
  // Ground point under the image centre at frame 20, as texture pixel.
  SceneRenderer probe(sc, tex);
  const aw::synth::CameraPose pm = probe.PoseAt(probe.TimeOfFrame(20));
  const Eigen::Vector3d ray = pm.world_from_cam.col(2);
  const Eigen::Vector3d g = pm.position_m + ray * (-pm.position_m.z() / ray.z());
  const double u = g.x() / sc.ground.m_per_px, v = -g.y() / sc.ground.m_per_px;
  const int n = tex.cols;
  const double uw = u - n * std::floor(u / n), vw = v - n * std::floor(v / n);
  ASSERT_GT(std::min(uw, vw), 30);
  ASSERT_LT(std::max(uw, vw), n - 30);
  cv::circle(
      tex,
      cv::Point(static_cast<int>(std::lround(uw * 16)), static_cast<int>(std::lround(vw * 16))),
      12 * 16, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA, 4);
  cv::circle(
      tex,
      cv::Point(static_cast<int>(std::lround(uw * 16)), static_cast<int>(std::lround(vw * 16))),
      5 * 16, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA, 4);
  SceneRenderer r(sc, tex);
  // The marker's ground point (the same point in every tile).
  const Eigen::Vector2d gp = r.GroundFromTexture(Eigen::Vector2d(uw, vw)) +
                             (g.head<2>() - r.GroundFromTexture(Eigen::Vector2d(uw, vw)));
  cv::Mat img, gray;
  for (int i : {5, 20, 40}) {
    FrameTruth truth;
    r.Render(i, &img, &truth);
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    Eigen::Vector2d expect;
    ASSERT_TRUE(aw::synth::ProjectPoint(r.intrinsics(), r.PoseAt(r.TimeOfFrame(i)),
                                        Eigen::Vector3d(gp.x(), gp.y(), 0), &expect));
    double sw = 0, sx = 0, sy = 0;
    const int x0 = static_cast<int>(expect.x()), y0 = static_cast<int>(expect.y());
    for (int y = y0 - 16; y <= y0 + 16; ++y)
      for (int x = x0 - 16; x <= x0 + 16; ++x) {
        if (x < 0 || y < 0 || x >= gray.cols || y >= gray.rows) continue;
        const double w = std::max(0, gray.at<uint8_t>(y, x) - 128);
        sw += w, sx += w * x, sy += w * y;
      }
    ASSERT_GT(sw, 1000.0) << "marker not found in frame " << i;
    EXPECT_LT(std::hypot(sx / sw - expect.x(), sy / sw - expect.y()), 1.0) << "frame " << i;
  }
}

// A smooth tile-periodic texture seen from low over many tiles: every ground pixel shows the
// texture at the point the true homography gives, whichever tile and texture level it falls in.
TEST(SynthRender, GroundShowsTheTextureWhereTheHomographyPointsAcrossManyTiles) {
  json j = SmallScene();
  j["width_px"] = 640;
  j["height_px"] = 480;
  j["camera"]["path"] = json::parse(
      R"({"kind": "straight", "start_m": [13, -7, 120], "heading_deg": 33, "speed_mps": 20})");
  j["camera"]["mount"] = json::parse(R"({"pitch_deg": -22})");
  j["camera"]["jitter"] = json::parse(R"({"roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0})");
  j["ground"]["m_per_px"] = 0.25;  // a 128 m tile
  const Scenario sc = Parse(j);
  const int n = 512;
  const auto texel = [n](double u, double v) {
    return 128 + 50 * std::sin(2 * M_PI * u / n) + 30 * std::cos(2 * M_PI * v / n);
  };
  cv::Mat tex(n, n, CV_8UC3);
  for (int v = 0; v < n; ++v)
    for (int u = 0; u < n; ++u)
      tex.at<cv::Vec3b>(v, u) = cv::Vec3b::all(cv::saturate_cast<uint8_t>(texel(u, v)));
  SceneRenderer r(sc, tex);
  cv::Mat img;
  for (int i : {0, 20}) {
    r.Render(i, &img, nullptr);
    const Eigen::Matrix3d ground_from_img = r.ImageFromGroundAt(r.TimeOfFrame(i)).inverse();
    double sum = 0, worst = 0;
    long count = 0;
    std::set<std::pair<long, long>> tiles;
    for (int y = img.rows / 2; y < img.rows; y += 3)
      for (int x = 0; x < img.cols; x += 3) {
        const Eigen::Vector3d g = ground_from_img * Eigen::Vector3d(x, y, 1);
        const double u = g.x() / g.z() / sc.ground.m_per_px,
                     v = -g.y() / g.z() / sc.ground.m_per_px;
        tiles.insert({static_cast<long>(std::floor(u / n)), static_cast<long>(std::floor(v / n))});
        const double err = std::abs(img.at<cv::Vec3b>(y, x)[1] - texel(u, v));
        sum += err, worst = std::max(worst, err), ++count;
      }
    EXPECT_GE(tiles.size(), 6u) << "frame " << i;  // the view spans many tiles
    EXPECT_LT(sum / count, 1.0) << "frame " << i;
    EXPECT_LT(worst, 4.0) << "frame " << i;
  }
}

json EncounterScene() {
  json j = SmallScene();
  j["duration_s"] = 3.0;
  j["camera"]["path"] = json::parse(
      R"({"kind": "straight", "start_m": [0, 0, 200], "heading_deg": 0, "speed_mps": 20})");
  j["camera"]["mount"] = json::parse(R"({"pitch_deg": -10})");
  j["objects"] = json::parse(R"([
    {"id": 1, "model": "fixed_wing", "span_m": 4, "approaching": true,
     "trajectory": {"kind": "encounter", "cpa_time_s": 3.2, "cpa_offset_m": [0, 4, -3],
                    "rel_velocity_mps": [-40, 0, 1.5]}},
    {"id": 2, "model": "bwb", "span_m": 3,
     "trajectory": {"kind": "encounter", "cpa_time_s": -0.5, "cpa_offset_m": [6, -3, -2],
                    "rel_velocity_mps": [25, -2, -1]}},
    {"id": 3, "model": "bird", "span_m": 1, "flap_hz": 4, "flap_deg": 40,
     "trajectory": {"kind": "arc", "range_m": 30, "elevation_deg": -6, "bearing_deg": -10,
                    "bearing_rate_dps": 4}}
  ])");
  return j;
}

TEST(SynthObjects, ApproachingGrowsRecedingShrinksSizeFollowsInverseRange) {
  const Scenario sc = Parse(EncounterScene());
  SceneRenderer r(sc, aw::synth::MakeProceduralGround(sc.ground, 1));
  EXPECT_NEAR(r.closest_approaches()[0].time_s, 3.2, 0.05);
  EXPECT_NEAR(r.closest_approaches()[0].range_m, 5.0, 0.2);
  std::vector<FrameTruth> tr;
  for (int i = 0; i < r.frame_count(); ++i) tr.push_back(r.Truth(i));
  // Approaching: visible throughout, its width grows, and width * range is near constant.
  int grow = 0, steps = 0;
  for (size_t i = 10; i < tr.size(); i += 10) {
    const auto& a = tr[i - 10].objects[0];
    const auto& b = tr[i].objects[0];
    ASSERT_TRUE(a.visible && b.visible) << i;
    ++steps;
    grow += b.w_px > a.w_px;
    EXPECT_LT(b.range_m, a.range_m);
  }
  EXPECT_EQ(grow, steps);
  const auto& o1a = tr[5].objects[0];
  const auto& o1b = tr[80].objects[0];
  EXPECT_GT(o1b.w_px, 2.5 * o1a.w_px);
  const double ka = o1a.w_px * o1a.range_m, kb = o1b.w_px * o1b.range_m;
  EXPECT_NEAR(kb / ka, 1.0, 0.2) << o1a.w_px << "@" << o1a.range_m << " " << o1b.w_px << "@"
                                 << o1b.range_m;
  EXPECT_GT(tr[5].objects[0].time_to_cpa_s, 3.0);
  // Receding: shrinks.
  const auto& o2a = tr[3].objects[1];
  const auto& o2b = tr[85].objects[1];
  ASSERT_TRUE(o2a.visible && o2b.visible);
  EXPECT_LT(o2b.w_px, 0.5 * o2a.w_px);
  EXPECT_GT(o2b.range_m, 2 * o2a.range_m);
  // Bird at constant range: the wing beat makes its width oscillate.
  double wmin = 1e9, wmax = 0;
  for (const auto& f : tr) {
    ASSERT_TRUE(f.objects[2].visible);
    EXPECT_NEAR(f.objects[2].range_m, 30.0, 1e-6);
    wmin = std::min(wmin, f.objects[2].w_px), wmax = std::max(wmax, f.objects[2].w_px);
  }
  EXPECT_GT(wmax - wmin, 2.0);
}

TEST(SynthObjects, TruthBoxIsTheTightBoxOfTheDrawnPixels) {
  json j = EncounterScene();
  const json objects = j["objects"];
  j["objects"] = json::array();
  const Scenario without = Parse(j);
  // Uniform ground, so that every drawn pixel's contrast is the object's own.
  const cv::Mat tex(64, 64, CV_8UC3, cv::Scalar(40, 150, 90));
  SceneRenderer b(without, tex);
  cv::Mat ia, ib, diff;
  for (size_t k = 0; k < objects.size(); ++k) {
    j["objects"] = json::array({objects[k]});
    SceneRenderer a(Parse(j), tex);  // this object alone
    for (int i : {10, 60}) {
      FrameTruth ta;
      a.Render(i, &ia, &ta);
      b.Render(i, &ib, nullptr);
      cv::absdiff(ia, ib, diff);
      cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
      const auto& o = ta.objects[0];
      ASSERT_TRUE(o.visible);
      const cv::Rect box(static_cast<int>(o.x_px), static_cast<int>(o.y_px),
                         static_cast<int>(o.w_px), static_cast<int>(o.h_px));
      // "Drawn" = at least half the object's contrast (antialiased edges fade out beyond).
      double maxd = 0;
      cv::minMaxLoc(diff, nullptr, &maxd);
      ASSERT_GT(maxd, 20.0);
      const cv::Rect drawn = cv::boundingRect(diff > 0.5 * maxd);
      const std::string where = "object " + std::to_string(o.id) + " frame " + std::to_string(i);
      EXPECT_LE(std::abs(drawn.x - box.x), 1) << where;
      EXPECT_LE(std::abs(drawn.y - box.y), 1) << where;
      EXPECT_LE(std::abs(drawn.br().x - box.br().x), 1) << where;
      EXPECT_LE(std::abs(drawn.br().y - box.br().y), 1) << where;
      // Nothing drawn at all outside the box grown by the antialiasing margin.
      const cv::Rect grown = (box + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect(0, 0, 320, 240);
      cv::Mat outside = diff.clone();
      outside(grown).setTo(0);
      EXPECT_EQ(cv::countNonZero(outside), 0) << where;
    }
  }
}

// An object's contrast_gl is the mean grey-level step it makes over what it hides.
// - On black ground without haze a drawn pixel is the object's colour times its shading (and
//   its antialiased coverage), so doubling the colour doubles the contrast.
// - On a uniform ground it lies between the mean step over every pixel the object changes
//   (faint antialiased fringes included) and the mean over the pixels changed by at least half
//   the largest step (equal for a one-colour object), both measured between the frame rendered
//   with and without it.
// - Truth() has no pixels to measure: NaN.
TEST(SynthObjects, ContrastIsTheGreyStepOverWhatTheObjectHides) {
  json j = EncounterScene();
  const json objects = j["objects"];
  const auto render_alone = [&](size_t k, const json& colour, const cv::Mat& tex, int frame,
                                cv::Mat* img) {
    json one = objects[k];
    if (!colour.is_null()) one["color_rgb"] = colour;
    j["objects"] = json::array({one});
    SceneRenderer r(Parse(j), tex);
    FrameTruth t;
    r.Render(frame, img, &t);
    EXPECT_TRUE(std::isnan(r.Truth(frame).objects[0].contrast_gl));
    return t.objects[0];
  };
  const cv::Mat black(64, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat green(64, 64, CV_8UC3, cv::Scalar(40, 150, 90));
  j["objects"] = json::array();
  SceneRenderer empty(Parse(j), green);
  cv::Mat img, bg, gray_img, gray_bg, step;
  int checked = 0;
  for (size_t k = 0; k < objects.size(); ++k)
    for (int i : {10, 60}) {
      const std::string where = "object " + std::to_string(k + 1) + " frame " + std::to_string(i);
      const auto dim = render_alone(k, json::array({60, 50, 40}), black, i, &img);
      const auto bright = render_alone(k, json::array({120, 100, 80}), black, i, &img);
      if (!dim.visible || dim.ground_share < 1) continue;  // against sky: not linear
      ASSERT_GT(dim.contrast_gl, 5.0) << where;
      EXPECT_NEAR(bright.contrast_gl / dim.contrast_gl, 2.0, 0.05) << where;

      const auto o = render_alone(k, json(), green, i, &img);
      empty.Render(i, &bg, nullptr);
      img.convertTo(img, CV_32F);
      bg.convertTo(bg, CV_32F);
      cv::cvtColor(img, gray_img, cv::COLOR_BGR2GRAY);
      cv::cvtColor(bg, gray_bg, cv::COLOR_BGR2GRAY);
      cv::absdiff(gray_img, gray_bg, step);
      double max_step = 0;
      cv::minMaxLoc(step, nullptr, &max_step);
      const double changed = cv::mean(step, step > 0.5)[0];
      const double solid = cv::mean(step, step >= 0.5 * max_step)[0];
      EXPECT_GT(o.contrast_gl, changed) << where;
      EXPECT_LE(o.contrast_gl, solid + 1e-3) << where;  // float images
      ++checked;
    }
  EXPECT_GE(checked, 3);
}

TEST(SynthRender, SameSeedSameFramesDifferentSeedDifferent) {
  json j = EncounterScene();
  j["imaging"]["noise_sigma"] = 2.0;
  j["imaging"]["blur_exposure"] = 0.5;
  j["exposure"] = json::parse(R"({"random_amp": 0.05})");
  const Scenario s1 = Parse(j);
  j["seed"] = 6;
  const Scenario s2 = Parse(j);
  SceneRenderer a(s1), b(s1), c(s2);
  cv::Mat fa, fb, fc;
  for (int i : {0, 7, 40}) {
    FrameTruth ta, tb, tc;
    a.Render(i, &fa, &ta);
    b.Render(i, &fb, &tb);
    c.Render(i, &fc, &tc);
    EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0) << i;
    EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1) / static_cast<double>(fa.total()), 5.0) << i;
    EXPECT_EQ(ta.objects[0].x_px, tb.objects[0].x_px);
    EXPECT_EQ((ta.curr_from_prev - tb.curr_from_prev).norm(), 0.0);
  }
  // Frames do not depend on rendering order.
  a.Render(7, &fa, nullptr);
  SceneRenderer d(s1);
  d.Render(7, &fb, nullptr);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
}

TEST(SynthClip, SameSeedGivesIdenticalGroundTruthFiles) {
  aw::test::TempDir tmp("synth-seed");
  const std::string scen = tmp / "enc.json";
  json j = EncounterScene();
  j["duration_s"] = 1.0;
  aw::WriteFileAtomic(scen, j.dump());
  const std::string q = aw::test::ShellQuote(scen);
  ASSERT_EQ(
      aw::test::RunAerowatch("synth " + q + " --out " + aw::test::ShellQuote(tmp / "a")).exit_code,
      0);
  ASSERT_EQ(
      aw::test::RunAerowatch("synth " + q + " --out " + aw::test::ShellQuote(tmp / "b")).exit_code,
      0);
  ASSERT_EQ(
      aw::test::RunAerowatch("synth " + q + " --seed 77 --out " + aw::test::ShellQuote(tmp / "c"))
          .exit_code,
      0);
  for (const char* f : {"gt.csv", "gt_frames.csv", "gt_objects.json", "info.json"})
    EXPECT_EQ(aw::ReadFileText(tmp / ("a/" + std::string(f))),
              aw::ReadFileText(tmp / ("b/" + std::string(f))))
        << f;
  EXPECT_NE(aw::ReadFileText(tmp / "a/info.json"), aw::ReadFileText(tmp / "c/info.json"));
  const auto rows = aw::ReadMotCsv(tmp / "a/gt.csv");
  ASSERT_FALSE(rows.empty());
  std::set<int> ids;
  for (const auto& r : rows) {
    ids.insert(r.id);
    EXPECT_GE(r.frame, 1);
    EXPECT_LE(r.frame, 30);
    EXPECT_GE(r.x_px, 0);
    EXPECT_LE(r.x_px + r.w_px, 320);
    EXPECT_EQ(r.cls, r.id == 3 ? 4 : 1);
  }
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3}));
  const json info = json::parse(aw::ReadFileText(tmp / "a/info.json"));
  EXPECT_EQ(info["width"], 320);
  EXPECT_EQ(info["frames"], 30);
  const json objs = json::parse(aw::ReadFileText(tmp / "a/gt_objects.json"));
  EXPECT_EQ(objs["objects"][0]["approaching"], true);
  EXPECT_EQ(objs["objects"][1]["approaching"], false);
}

TEST(SynthScenarios, EveryBundledScenarioParsesAndServesItsPurpose) {
  const std::string dir = aw::test::SourceDir() + "/assets/scenarios";
  std::set<std::string> names;
  bool has_vga = false, has_hd = false;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    Scenario sc;
    ASSERT_NO_THROW(sc = aw::synth::LoadScenario(e.path().string()));
    EXPECT_EQ(sc.name, e.path().stem().string());
    names.insert(sc.name);
    has_vga |= sc.width_px == 640 && sc.height_px == 480;
    has_hd |= sc.width_px == 1280 && sc.height_px == 720;
    EXPECT_GE(sc.duration_s, 6.0);
    EXPECT_LE(sc.duration_s, 12.0);
    // Geometry with a tiny texture (fast): every object is seen; approaching ones come close
    // inside the clip, the others never do.
    SceneRenderer r(sc, cv::Mat(64, 64, CV_8UC3, cv::Scalar(90, 120, 100)));
    for (size_t k = 0; k < sc.objects.size(); ++k) {
      int seen = 0;
      for (int i = 0; i < r.frame_count(); i += 3) seen += r.Truth(i).objects[k].visible;
      EXPECT_GT(seen, r.frame_count() / 3 / 4) << "object " << sc.objects[k].id;
      const auto& ca = r.closest_approaches()[k];
      if (sc.objects[k].approaching) {
        EXPECT_LT(ca.range_m, 25.0) << sc.objects[k].id;
        EXPECT_GT(ca.time_s, 2.0);
        EXPECT_LT(ca.time_s, sc.duration_s);
      } else {
        // Non-threats: never closer than 25 m inside the clip.
        for (int i = 0; i < r.frame_count(); ++i)
          EXPECT_GT(r.RangeAt(k, r.TimeOfFrame(i)), 25.0) << sc.objects[k].id << " frame " << i;
      }
    }
  }
  for (const char* n : {"paper_head_on_circle", "long_range_approach", "approach_with_crossing",
                        "crossing_only", "receding_only", "bird_only", "ground_vehicle_only",
                        "exposure_flicker", "sky_dominant", "heavy_shake"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_TRUE(has_vga);
  EXPECT_TRUE(has_hd);
}

void ExpectRejected(const json& j, const std::string& key) {
  try {
    Parse(j);
    ADD_FAILURE() << "accepted; expected rejection of " << key;
  } catch (const aw::Error& e) {
    EXPECT_EQ(e.code(), aw::ExitCode::kInputError);
    const std::string w = e.what();
    EXPECT_NE(w.find("test.json"), std::string::npos) << w;
    EXPECT_NE(w.find("'" + key + "'"), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
}

TEST(SynthScenarios, BadScenariosAreRejectedNamingTheKey) {
  json j = EncounterScene();
  j["camera"]["path"]["radius_m"] = -3;
  ExpectRejected(j, "camera.path.radius_m");
  j = EncounterScene();
  j["objects"][1]["trajectory"]["bogus"] = 1;
  ExpectRejected(j, "objects[1].trajectory.bogus");
  j = EncounterScene();
  j["objects"][0]["model"] = "zeppelin";
  ExpectRejected(j, "objects[0].model");
  j = EncounterScene();
  j["width_px"] = "wide";
  ExpectRejected(j, "width_px");
  j = EncounterScene();
  j["ground"]["size_px"] = 1000;
  ExpectRejected(j, "ground.size_px");
  j = EncounterScene();
  j["objects"][2]["id"] = 1;
  ExpectRejected(j, "objects[2].id");
  j = EncounterScene();
  j["exposure"] = json::parse(R"({"steps": [{"time_s": 1, "gian": 2}]})");
  ExpectRejected(j, "exposure.steps[0].gian");
  j = EncounterScene();
  j["camera"]["mount"]["sky_fraction"] = 0.5;
  ExpectRejected(j, "camera.mount.sky_fraction");
}

TEST(SynthClip, CliRejectsBadFilesWithOneLine) {
  aw::test::TempDir tmp("synth-bad");
  aw::WriteFileAtomic(tmp / "bad.json", R"({"fps": 30, "camera": {"hfov_deg": 500}})");
  auto res = aw::test::RunAerowatch("synth " + aw::test::ShellQuote(tmp / "bad.json") + " --out " +
                                    aw::test::ShellQuote(tmp / "o"));
  EXPECT_EQ(res.exit_code, 4) << res.output;
  EXPECT_NE(res.output.find("bad.json: key 'camera.hfov_deg'"), std::string::npos) << res.output;
  aw::WriteFileAtomic(tmp / "nojson.json", "{ not json");
  res = aw::test::RunAerowatch("synth " + aw::test::ShellQuote(tmp / "nojson.json") + " --out " +
                               aw::test::ShellQuote(tmp / "o"));
  EXPECT_EQ(res.exit_code, 4) << res.output;
  EXPECT_NE(res.output.find("nojson.json: not valid JSON"), std::string::npos) << res.output;
  res = aw::test::RunAerowatch("synth " + aw::test::ShellQuote(tmp / "missing.json") + " --out " +
                               aw::test::ShellQuote(tmp / "o"));
  EXPECT_EQ(res.exit_code, 4) << res.output;
  EXPECT_FALSE(std::filesystem::exists(tmp / "o/clip.mp4"));
}

}  // namespace

namespace {

TEST(SynthRender, ExposureScheduleScalesBrightness) {
  json j = SmallScene();
  const Scenario plain = Parse(j);
  j["exposure"] = json::parse(R"({"steps": [{"time_s": 0.5, "gain": 1.4}]})");
  const Scenario stepped = Parse(j);
  const cv::Mat tex = aw::synth::MakeProceduralGround(plain.ground, 1);
  SceneRenderer a(plain, tex), b(stepped, tex);
  cv::Mat fa, fb;
  a.Render(10, &fa, nullptr);  // before the step: identical
  b.Render(10, &fb, nullptr);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  a.Render(30, &fa, nullptr);  // after: 1.4 times brighter
  b.Render(30, &fb, nullptr);
  const double ratio = cv::mean(fb)[1] / cv::mean(fa)[1];
  EXPECT_NEAR(ratio, 1.4, 0.05);
}

TEST(SynthGround, PhotographIsMirrorTiledAndAMissingOneNamesTheKey) {
  aw::test::TempDir tmp("synth-photo");
  cv::Mat photo(100, 130, CV_8UC3, cv::Scalar(30, 90, 60));
  cv::rectangle(photo, cv::Rect(10, 10, 20, 30), cv::Scalar(200, 200, 200), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(tmp / "field.png", photo));
  json j = SmallScene();
  j["ground"] = json::parse(R"({"kind": "photo", "photo_path": "field.png", "m_per_px": 0.3})");
  const Scenario sc = aw::synth::ParseScenario(j, tmp / "scene.json");
  EXPECT_EQ(sc.ground.photo_path, tmp / "field.png");  // relative to the scenario file
  const cv::Mat tex = aw::synth::MakeGroundTexture(sc.ground, 1, sc.source);
  ASSERT_EQ(tex.cols, 2 * 128);  // cropped to a multiple of 32, mirrored
  ASSERT_EQ(tex.rows, 2 * 96);
  // Mirror symmetry: seamless when tiled.
  EXPECT_EQ(tex.at<cv::Vec3b>(20, 15), tex.at<cv::Vec3b>(20, 255 - 15));
  EXPECT_EQ(tex.at<cv::Vec3b>(20, 15), tex.at<cv::Vec3b>(191 - 20, 15));
  SceneRenderer r(sc, tex);
  cv::Mat img;
  r.Render(0, &img, nullptr);
  EXPECT_GT(cv::norm(img, cv::NORM_L1), 0.0);

  j["ground"]["photo_path"] = "missing.png";
  const Scenario bad = aw::synth::ParseScenario(j, tmp / "scene.json");
  try {
    aw::synth::MakeGroundTexture(bad.ground, 1, bad.source);
    ADD_FAILURE() << "missing photo accepted";
  } catch (const aw::Error& e) {
    EXPECT_EQ(e.code(), aw::ExitCode::kInputError);
    EXPECT_NE(std::string(e.what()).find("'ground.photo_path'"), std::string::npos) << e.what();
  }
}

}  // namespace
