// `aerowatch report` and `report-suite` through the real binary, with DISPLAY unset (the
// child inherits this process's environment): the bundled clip's report has every section,
// every inlined image decodes and is the PNG file of the same name, and summary.json agrees with
// what `aerowatch track` writes for the same clip and parameters. The bundled clip's report is
// kept in the build folder (build/release/report-default/) for CI to archive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/common/fs_util.hpp"
#include "core/params/params.hpp"
#include "core/params/params_io.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "tests/test_support.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/report.hpp"

namespace {

// The bundled clip's report is made with the shipped defaults, as the README's quick start
// makes it: the default warning rule (the collision decision) warns on the clip's
// approaching aircraft, and the page's warning strips and summary are what this test checks.
// kWarnRule lists the --set overrides of the run (none: nothing may be marked changed).
const std::vector<std::string> kWarnRule = {};
std::string WarnRuleArgs() {
  std::string a;
  for (const std::string& kv : kWarnRule) a += " --set " + kv;
  return a;
}

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<unsigned char> Unbase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;  // '=' padding
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// The build folder: where the aerowatch binary is (CI keeps report-default/ there).
std::string BuildDir() {
  return fs::path(AW_BINARY).parent_path().string();
}

std::string ShellOut(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[512];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

TEST(ReportBase64, RoundTripsEveryLength) {
  for (size_t n = 0; n < 10; ++n) {
    std::vector<unsigned char> bytes;
    for (size_t i = 0; i < n; ++i) bytes.push_back(static_cast<unsigned char>(37 * i + 250));
    const std::string b = aw::ui::Base64(bytes);
    EXPECT_EQ(b.size() % 4, 0u);
    EXPECT_EQ(Unbase64(b), bytes) << n;
  }
  EXPECT_EQ(aw::ui::Base64({'M', 'a', 'n'}), "TWFu");
  EXPECT_EQ(aw::ui::Base64({'M', 'a'}), "TWE=");
  EXPECT_EQ(aw::ui::HtmlEscape("<a href=\"x\">&</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;");
}

// The inlined images of a page: (alt = file name, decoded base64 bytes), in page order.
std::vector<std::pair<std::string, std::vector<unsigned char>>> InlinedImages(
    const std::string& html) {
  std::vector<std::pair<std::string, std::vector<unsigned char>>> out;
  const std::string tag = "<img alt=\"", data = ";base64,";
  for (size_t pos = html.find(tag); pos != std::string::npos; pos = html.find(tag, pos + 1)) {
    const size_t a = pos + tag.size();
    const size_t a_end = html.find('"', a);
    const size_t d = html.find(data, a_end);
    if (a_end == std::string::npos || d == std::string::npos) break;
    const size_t d0 = d + data.size();
    const size_t d_end = html.find('"', d0);
    if (d_end == std::string::npos) break;
    out.emplace_back(html.substr(a, a_end - a), Unbase64(html.substr(d0, d_end - d0)));
  }
  return out;
}

void CheckPage(const std::string& out) {
  const std::string html = aw::ReadFileText(out + "/index.html");
  for (const char* id : {"verdict", "summary", "evaluation", "timeline", "probability", "warnings",
                         "tracks", "contact-sheet", "timings", "parameters", "glossary"})
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  // Self-contained: no external script, style sheet or image.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  const auto images = InlinedImages(html);
  int warning_strips = 0, key_frames = 0;
  for (const auto& [file, png] : images) {
    const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_COLOR);
    ASSERT_FALSE(decoded.empty()) << file;
    EXPECT_GT(decoded.cols, 100) << file;
    const std::string on_disk = aw::ReadFileText(out + "/" + file);
    EXPECT_TRUE(
        on_disk.size() == png.size() &&
        std::equal(png.begin(), png.end(), on_disk.begin(),
                   [](unsigned char x, char y) { return x == static_cast<unsigned char>(y); }))
        << file << " differs from the inlined image";
    if (file.rfind("warning_frame_", 0) == 0) {
      ++warning_strips;
      EXPECT_GT(decoded.cols, 3 * decoded.rows) << file << ": four views side by side";
    }
    if (file.rfind("track_", 0) == 0) ++key_frames;
  }
  size_t image_files = 0;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".png" || e.path().extension() == ".jpg") ++image_files;
  EXPECT_EQ(images.size(), image_files);
  // Pictures of frames are JPEG, plots PNG; no picture carries the GUI's toolbar (its canvas
  // size is the clip's aspect, not the clip's plus a toolbar row).
  for (const auto& [file, bytes] : images) {
    const bool jpeg = file.size() > 4 && file.substr(file.size() - 4) == ".jpg";
    EXPECT_EQ(jpeg, file.rfind("track_", 0) == 0 || file.rfind("warning_frame_", 0) == 0 ||
                        file.rfind("filmstrip_", 0) == 0 || file.rfind("contact_sheet", 0) == 0)
        << file;
    if (file.rfind("track_", 0) == 0) {
      const cv::Mat im = cv::imdecode(bytes, cv::IMREAD_COLOR);
      EXPECT_EQ(im.cols * 3, im.rows * 4) << file << ": the 640x480 clip's canvas, no toolbar";
    }
  }
  // Without the video, the page of the bundled clip stays small enough to mail.
  EXPECT_LE(html.size(), 5u * 1000 * 1000);
  // The stage timings are listed in pipeline order.
  size_t last = 0;
  for (const char* stage :
       {"<td>decode</td>", "<td>pyramid</td>", "<td>flow</td>", "<td>features</td>",
        "<td>homography</td>", "<td>warp</td>", "<td>difference</td>", "<td>threshold</td>",
        "<td>morphology</td>", "<td>blobs</td>"}) {
    const size_t at = html.find(stage);
    ASSERT_NE(at, std::string::npos) << stage;
    EXPECT_GT(at, last) << stage << " out of pipeline order";
    last = at;
  }
  // Every metric shown has its glossary line; no key frame of a clutter track is captioned as a
  // closest approach.
  const std::string gloss = html.substr(html.find("id=\"glossary\""));
  for (const char* term : {"<dt>p</dt>", "<dt>&tau; (tau)</dt>", "<dt>MOTA</dt>", "<dt>IDF1</dt>",
                           "<dt>extended IoU</dt>", "<dt>lead</dt>"})
    EXPECT_NE(gloss.find(term), std::string::npos) << term;
  EXPECT_EQ(html.find("closest approach (largest box)"), std::string::npos);
  EXPECT_GE(key_frames, 2);
  const json events = json::parse(aw::ReadFileText(out + "/events.json"));
  EXPECT_EQ(warning_strips, static_cast<int>(std::min<size_t>(events["warnings"].size(), 24)));
  // The parameter table lists every descriptor row; exactly the --set keys are marked changed.
  for (const aw::ParamInfo& p : aw::ParamTable())
    EXPECT_NE(html.find("<td>" + p.key), std::string::npos) << p.key;
  size_t changed = 0;
  for (size_t at = html.find("(changed)</b></td>"); at != std::string::npos;
       at = html.find("(changed)</b></td>", at + 1))
    ++changed;
  EXPECT_EQ(changed, kWarnRule.size());
}

void CheckSummaryAgainstTrack(const std::string& clip, const std::string& out,
                              const std::string& track_dir) {
  const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
  const json ev = json::parse(aw::ReadFileText(track_dir + "/events.json"));
  ASSERT_TRUE(ev.contains("warnings"));
  ASSERT_FALSE(ev["warnings"].empty()) << "the bundled clip warns (README)";
  // At the default limit no track of the bundled clip gives up its key frames.
  EXPECT_EQ(sum["key_frames"]["tracks_released"], 0);
  EXPECT_LE(sum["key_frames"]["held_peak"].get<int>(), sum["key_frames"]["held_limit"].get<int>());
  ASSERT_EQ(sum["warnings"].size(), ev["warnings"].size());
  for (size_t i = 0; i < ev["warnings"].size(); ++i) {
    const json& a = sum["warnings"][i];
    const json& b = ev["warnings"][i];
    EXPECT_EQ(a["track_id"], b["track_id"]);
    EXPECT_EQ(a["frame"], b["frame"]);
    EXPECT_NEAR(a["time_s"].get<double>(), b["time_s"].get<double>(), 1e-9);
    EXPECT_NEAR(a["probability"].get<double>(), b["probability"].get<double>(), 1e-9);
    // The warned track is in the per-track summary with that first warning and key frames.
    bool found = false;
    for (const json& t : sum["tracks"])
      if (t["id"] == b["track_id"]) {
        found = true;
        EXPECT_EQ(t["first_warning_frame"], b["frame"]);
        EXPECT_FALSE(t["images"].empty());
      }
    EXPECT_TRUE(found) << "track " << b["track_id"];
  }
  EXPECT_EQ(sum["input"]["frames"], ev["frames"]);
  // The result files are the ones `track` writes (frames.csv differs only in its ms columns).
  for (const char* f : {"tracks.csv", "events.json"})
    EXPECT_EQ(aw::ReadFileText(out + "/" + f), aw::ReadFileText(track_dir + "/" + f)) << f;
  const std::string fa = aw::ReadFileText(out + "/frames.csv");
  const std::string fb = aw::ReadFileText(track_dir + "/frames.csv");
  EXPECT_EQ(std::count(fa.begin(), fa.end(), '\n'), std::count(fb.begin(), fb.end(), '\n'));
  EXPECT_EQ(fa.substr(0, fa.find('\n')), fb.substr(0, fb.find('\n')));
  // Input hash: the same as sha256sum's.
  const std::string sha = ShellOut("sha256sum " + aw::test::ShellQuote(clip));
  EXPECT_EQ(sum["input"]["sha256"].get<std::string>(), sha.substr(0, 64));
  EXPECT_EQ(sum["version"], AW_VERSION);
  aw::Params expected;
  aw::ApplyOverrides(kWarnRule, &expected);
  EXPECT_EQ(sum["params"], aw::ParamsToJson(expected));
  EXPECT_EQ(sum["params_changed"].size(), kWarnRule.size());
  // Per-stage timings over the frames, and the eval block from --gt.
  EXPECT_GT(sum["timings"]["flow"]["median_ms"].get<double>(), 0.0);
  EXPECT_GE(sum["timings"]["detection_stage"]["p95_ms"].get<double>(),
            sum["timings"]["detection_stage"]["median_ms"].get<double>());
  ASSERT_TRUE(sum.contains("eval"));
  EXPECT_EQ(sum["eval"], json::parse(aw::ReadFileText(out + "/eval.json")));
  // Every warning is on a ground-truth object or on clutter, and the page says how many.
  const int on_objects = sum["eval"]["warnings_on_objects"].get<int>();
  const int on_clutter = sum["eval"]["warnings_on_clutter"].get<int>();
  EXPECT_EQ(static_cast<size_t>(on_objects + on_clutter), sum["warnings"].size());
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(
      html.find("<td>" + std::to_string(on_objects) + " / " + std::to_string(on_clutter) + "</td>"),
      std::string::npos);
  // Answers first: each warning names the truth object eval attributes it to, and the lead
  // before that object's closest approach is eval's number; the verdict says it was warned.
  const json& objects = sum["eval"]["events"]["objects"];
  for (const json& w : sum["warnings"]) {
    ASSERT_TRUE(w.contains("truth_object")) << w;
    ASSERT_FALSE(w["truth_object"].is_null()) << "the bundled clip's warning is on its aircraft";
    for (const json& o : objects)
      if (o["id"] == w["truth_object"] && o["first_warning_frame"] == w["frame"]) {
        EXPECT_TRUE(o["approaching"].get<bool>());
        EXPECT_NEAR(w["lead_before_closest_s"].get<double>(),
                    o["time_to_closest_at_warning_s"].get<double>(), 1e-9);
      }
  }
  ASSERT_TRUE(sum["verdict"].is_array());
  const std::string first_line = sum["verdict"][0].get<std::string>();
  EXPECT_NE(
      first_line.find("WARNED at frame " + std::to_string(ev["warnings"][0]["frame"].get<int>())),
      std::string::npos)
      << first_line;
  EXPECT_NE(html.find(aw::ui::HtmlEscape(first_line)), std::string::npos);
  const size_t verdict_at = html.find("id=\"verdict\""), tables_at = html.find("id=\"summary\"");
  EXPECT_LT(verdict_at, tables_at) << "the verdict comes before the tables";
  EXPECT_NE(html.find("gt " + std::to_string(sum["warnings"][0]["truth_object"].get<int>()) +
                      " (approaching)"),
            std::string::npos);
  EXPECT_TRUE(sum["input"]["complete"].get<bool>());
}

// One test (one process under ctest): the bundled clip's report and `track` run once each.
TEST(ReportBundledClip, SectionsImagesAndSummaryAgreeWithTrack) {
  ::unsetenv("DISPLAY");  // the report must not need a display
  ::unsetenv("WAYLAND_DISPLAY");
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  const std::string out = BuildDir() + "/report-default";  // kept in the build folder for CI
  std::error_code ec;
  fs::remove_all(out, ec);
  const auto report = aw::test::RunAerowatch(
      "report " + aw::test::ShellQuote(clip) + " --out " + aw::test::ShellQuote(out) + " --gt " +
      aw::test::ShellQuote(aw::test::SourceDir() + "/assets/clips/default") + WarnRuleArgs());
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find(out + "/index.html"), std::string::npos) << report.output;
  for (const char* f : {"index.html", "summary.json", "tracks.csv", "events.json", "frames.csv",
                        "eval.json", "timeline.png", "probability.png", "contact_sheet.jpg"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  aw::test::TempDir track_dir("report-track");
  const auto track =
      aw::test::RunAerowatch("track " + aw::test::ShellQuote(clip) + " --out " +
                             aw::test::ShellQuote(track_dir.path()) + WarnRuleArgs());
  ASSERT_EQ(track.exit_code, 0) << track.output;
  {
    SCOPED_TRACE("index.html");
    CheckPage(out);
  }
  {
    SCOPED_TRACE("summary.json");
    CheckSummaryAgainstTrack(clip, out, track_dir.path());
  }
}

// A long flight warns many times: the page draws key frames and a filmstrip for the first
// --key-tracks warned tracks only (its size and the report's memory stay bounded), and its
// tables still list every warning.
TEST(ReportLongClip, KeyFramesAreDrawnForTheFirstKeyTracksWarnedTracksOnly) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-long");
  const std::string clip = dir / "twice.mkv";
  {
    aw::VideoSourceOptions so;
    so.bgr = true;
    aw::VideoSource src(aw::test::SourceDir() + "/assets/clips/default/clip.mp4", so);
    aw::VideoWriterOptions o;
    o.codec = "ffv1";
    aw::VideoWriter w(clip, src.info().width_px, src.info().height_px, o);
    aw::Frame f;
    for (int loop = 0; loop < 2; ++loop) {
      src.Rewind(0);
      while (src.Next(&f)) w.Write(f.bgr);
    }
    w.Close();
  }
  const std::string out = dir / "r";
  const auto r = aw::test::RunAerowatch("report " + aw::test::ShellQuote(clip) + " --out " +
                                        aw::test::ShellQuote(out) + " --key-tracks 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json events = json::parse(aw::ReadFileText(out + "/events.json"));
  std::vector<int> warned;
  for (const json& w : events["warnings"]) warned.push_back(w["track_id"].get<int>());
  std::sort(warned.begin(), warned.end());
  warned.erase(std::unique(warned.begin(), warned.end()), warned.end());
  ASSERT_GE(warned.size(), 2u) << "the clip played twice warns on two tracks";
  int filmstrips = 0;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("filmstrip_track_", 0) == 0) ++filmstrips;
  EXPECT_EQ(filmstrips, 1);
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(html.find("the first 1 warned tracks to end, with their filmstrips"),
            std::string::npos);
  for (int id : warned)  // every warned track keeps its row in the tracks table
    EXPECT_NE(html.find("<td>#" + std::to_string(id) + "</td>"), std::string::npos) << id;
}

// The frames held for key images are bounded: past the limit, unwarned tracks give up theirs
// (the report's memory stays flat with clip length) and a warned track keeps its warning image.
TEST(ReportHeldFrames, PastTheLimitUnwarnedTracksGiveUpTheirKeyFrames) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-held");
  aw::ui::ReportOptions o;
  o.video = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  o.out_dir = dir / "r";
  o.max_held_key_frames = 2;
  const aw::ui::ReportOutcome out =
      aw::ui::WriteReport(o, [](cv::Size s) { return std::make_unique<aw::ui::OsmesaTarget>(s); });
  ASSERT_GE(out.warnings, 1);
  const json sum = json::parse(aw::ReadFileText(o.out_dir + "/summary.json"));
  const json& k = sum["key_frames"];
  EXPECT_EQ(k["held_limit"], 2);
  EXPECT_GT(k["held_peak"].get<int>(), 2);
  EXPECT_GT(k["tracks_released"].get<int>(), 0);
  const json events = json::parse(aw::ReadFileText(o.out_dir + "/events.json"));
  for (const json& w : events["warnings"]) {
    const std::string f =
        o.out_dir + "/track_" + std::to_string(w["track_id"].get<int>()) + "_warning.jpg";
    EXPECT_TRUE(fs::exists(f)) << f;
  }
}

// A tiny clip: changed parameters are marked, --video burns in an overlay of every frame,
// --every sets the contact sheet.
TEST(ReportSmallClip, SetMarksChangedValuesAndVideoWritesTheOverlay) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-small");
  const std::string clip = dir / "small.mkv";
  {
    aw::VideoWriterOptions o;
    o.codec = "ffv1";
    o.gray = true;
    aw::VideoWriter w(clip, 160, 120, o);
    cv::RNG rng(5);
    cv::Mat tex(30, 50, CV_8U), world, frame;
    rng.fill(tex, cv::RNG::UNIFORM, 40, 200);
    cv::resize(tex, world, cv::Size(200, 150), 0, 0, cv::INTER_CUBIC);
    for (int k = 0; k < 12; ++k) {
      world(cv::Rect(k, 0, 160, 120)).copyTo(frame);
      cv::rectangle(frame, cv::Rect(30 + 5 * k, 40, 8, 6), cv::Scalar(255), cv::FILLED);
      w.Write(frame);
    }
    w.Close();
  }
  const std::string out = dir / "r";
  const auto r = aw::test::RunAerowatch("report " + aw::test::ShellQuote(clip) + " --out " +
                                        aw::test::ShellQuote(out) +
                                        " --set detect.threshold=31 --video --every 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = aw::ReadFileText(out + "/index.html");
  EXPECT_NE(html.find("<td>detect.threshold <b>(changed)</b></td><td>31</td>"), std::string::npos);
  const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
  EXPECT_EQ(sum["params_changed"], json::array({"detect.threshold"}));
  EXPECT_EQ(sum["params"]["detect"]["threshold"], 31);
  // Contact sheet of frames 1, 6, 11: one row of three 320-px cells.
  const cv::Mat sheet = cv::imread(out + "/contact_sheet.jpg");
  ASSERT_FALSE(sheet.empty());
  EXPECT_EQ(sheet.cols, 3 * (320 + 4));
  // The overlay is embedded (beside the page) as H.264 a browser plays.
  EXPECT_NE(html.find("<video controls muted preload=\"metadata\" src=\"overlay.mp4\""),
            std::string::npos);
  aw::VideoSource overlay(out + "/overlay.mp4");
  EXPECT_EQ(overlay.info().codec, "h264");
  // 8-bit 4:2:0 (the writer marks it full range, which FFmpeg names yuvj420p).
  EXPECT_TRUE(overlay.info().pixel_format == "yuv420p" || overlay.info().pixel_format == "yuvj420p")
      << overlay.info().pixel_format;
  EXPECT_EQ(overlay.info().frame_count, 12);
  EXPECT_EQ(overlay.info().width_px, 160);
  EXPECT_EQ(overlay.info().height_px, 120);
}

// Clips too small or odd-sized for a 4:2:0 overlay (1x1, one pixel wide or high, odd sides):
// `report --video` writes an overlay of every frame, scaled up so its shorter side is 64 px (a
// 1x1 clip cannot be shown at its own size), each side even.
TEST(ReportTinyClip, VideoWritesAnOverlayOfEveryFrameForTinyAndOddSizes) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-tiny");
  struct Size {
    int w, h;
  };
  for (const Size size : {Size{1, 1}, Size{1, 2}, Size{33, 1}, Size{3, 5}}) {
    const std::string name = std::to_string(size.w) + "x" + std::to_string(size.h);
    SCOPED_TRACE(name);
    const std::string clip = dir / (name + ".mkv");
    {
      aw::VideoWriterOptions o;
      o.codec = "ffv1";
      o.gray = true;
      aw::VideoWriter w(clip, size.w, size.h, o);
      for (int k = 0; k < 6; ++k) w.Write(cv::Mat(size.h, size.w, CV_8UC1, cv::Scalar(40 * k)));
      w.Close();
    }
    const std::string out = dir / ("r" + name);
    const auto r = aw::test::RunAerowatch("report " + aw::test::ShellQuote(clip) + " --out " +
                                          aw::test::ShellQuote(out) + " --video");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    aw::VideoSource overlay(out + "/overlay.mp4");
    EXPECT_EQ(overlay.info().frame_count, 6);
    const int w = overlay.info().width_px, h = overlay.info().height_px;
    EXPECT_EQ(std::min(w, h), 64) << w << "x" << h;
    EXPECT_EQ(w % 2, 0);
    EXPECT_EQ(h % 2, 0);
    EXPECT_NE(aw::ReadFileText(out + "/index.html").find("src=\"overlay.mp4\""), std::string::npos);
  }
}

// A clip with a display rotation: the report says what was done with it, in summary.json
// (input.notes), on the page and on stderr; a clip without has no note.
TEST(ReportNotes, RotationMetadataIsNotedInTheSummaryAndOnThePage) {
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-rotated");
  const std::string plain = dir / "plain.mp4", rotated = dir / "rotated.mp4";
  {
    aw::VideoWriter w(plain, 160, 120);
    for (int k = 0; k < 8; ++k) w.Write(cv::Mat(120, 160, CV_8UC1, cv::Scalar(20 * k)));
    w.Close();
  }
  const std::string cmd = "ffmpeg -v error -y -i " + aw::test::ShellQuote(plain) +
                          " -c copy -metadata:s:v:0 rotate=90 " + aw::test::ShellQuote(rotated);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const std::string& clip : {plain, rotated}) {
    SCOPED_TRACE(clip);
    const std::string out = clip + ".report";
    const auto r = aw::test::RunAerowatch("report " + aw::test::ShellQuote(clip) + " --out " +
                                          aw::test::ShellQuote(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json sum = json::parse(aw::ReadFileText(out + "/summary.json"));
    ASSERT_TRUE(sum["input"]["notes"].is_array());
    const std::string html = aw::ReadFileText(out + "/index.html");
    if (clip == plain) {
      EXPECT_TRUE(sum["input"]["notes"].empty());
      EXPECT_EQ(html.find("class=\"input-note\""), std::string::npos);
      EXPECT_EQ(r.output.find("aerowatch: note: "), std::string::npos) << r.output;
      continue;
    }
    ASSERT_EQ(sum["input"]["notes"].size(), 1u);
    const std::string note = sum["input"]["notes"][0].get<std::string>();
    EXPECT_NE(note.find("deg clockwise rotation; frames are analysed as stored"), std::string::npos)
        << note;
    EXPECT_NE(html.find("<p class=\"input-note\">Note: "), std::string::npos);
    EXPECT_NE(r.output.find("aerowatch: note: " + note), std::string::npos) << r.output;
  }
}

TEST(ReportCli, MissingVideoIsOneLineAndWritesNothing) {
  aw::test::TempDir dir("report-bad");
  const std::string out = dir / "out";
  const auto r = aw::test::RunAerowatch("report " + aw::test::ShellQuote(dir / "nope.mp4") +
                                        " --out " + aw::test::ShellQuote(out));
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("nope.mp4"), std::string::npos);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(out + "/index.html"));
}

// When OSMesa cannot make a context (here: a Gallium driver Mesa does not have, which makes
// some Mesa builds crash inside OSMesaCreateContextExt) the report fails with one line and
// exit code 7, before any work.
TEST(ReportCli, NoOsmesaContextIsExitCode7AndOneLine) {
  aw::test::TempDir dir("report-nogl");
  ::setenv("GALLIUM_DRIVER", "no_such_driver", 1);
  const auto r = aw::test::RunAerowatch(
      "report " + aw::test::ShellQuote(aw::test::SourceDir() + "/assets/clips/default/clip.mp4") +
      " --out " + aw::test::ShellQuote(dir / "out"));
  ::unsetenv("GALLIUM_DRIVER");
  if (r.exit_code == 0) GTEST_SKIP() << "this Mesa falls back to a working driver";
  EXPECT_EQ(r.exit_code, 7) << r.output;
  EXPECT_NE(r.output.find("OSMesa"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out/index.html"));
}

}  // namespace
