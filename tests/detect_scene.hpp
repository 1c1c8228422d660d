// In-test synthetic scenes for the detection tests: a textured ground plane seen by a moving
// camera (each frame is a known homography of the texture, so curr_from_prev is exact) with an
// optional small dark object moving independently. Deterministic for a seed.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/types/frame_result.hpp"

namespace aw::test {

// A usable frame-to-frame homography result holding h (curr_from_prev).
inline HomographyResult Usable(const cv::Matx33d& h) {
  HomographyResult r;
  r.curr_from_prev = h;
  r.ok = true;
  r.status = HomographyStatus::kOk;
  return r;
}

// Cluttered ground: multi-scale smoothed noise plus a few fields and roads.
inline cv::Mat MakeGroundTexture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat acc(size, CV_32F, cv::Scalar(0));
  for (int scale : {64, 16, 4, 1}) {
    cv::Mat small(std::max(2, size.height / scale), std::max(2, size.width / scale), CV_32F);
    rng.fill(small, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::Mat up;
    cv::resize(small, up, size, 0, 0, cv::INTER_CUBIC);
    acc += up * (scale >= 16 ? 60.0 : scale >= 4 ? 35.0 : 18.0);
  }
  for (int i = 0; i < 25; ++i) {
    const cv::Point p(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Size s(rng.uniform(10, 80), rng.uniform(10, 80));
    cv::rectangle(acc, cv::Rect(p, s), cv::Scalar(rng.uniform(20.0, 120.0)), cv::FILLED);
  }
  for (int i = 0; i < 6; ++i)
    cv::line(acc, {rng.uniform(0, size.width), 0}, {rng.uniform(0, size.width), size.height},
             cv::Scalar(rng.uniform(0.0, 140.0)), rng.uniform(2, 6));
  cv::Mat out;
  acc.convertTo(out, CV_8U, 1.0, 20.0);
  cv::GaussianBlur(out, out, cv::Size(3, 3), 0.8);
  return out;
}

struct SceneOptions {
  cv::Size frame{320, 240};
  int frames = 30;
  unsigned seed = 7;
  double pan_px = 2.5;          // camera pan per frame (texture px)
  double rotate_rad = 0.002;    // roll per frame
  double zoom = 0.002;          // scale change per frame
  double noise_sigma = 1.5;     // sensor noise, grey levels
  bool object = true;           // a small dark object moving independently
  double object_side_px = 6.0;  //
  double object_grey = 15.0;    // the object's grey level (the ground averages ~110)
  cv::Point2d object_start{80, 120};
  cv::Point2d object_velocity{3.0, -0.8};  // px per frame in image coordinates
  bool featureless = false;                // uniform grey ground (no texture at all)
};

struct Scene {
  std::vector<cv::Mat> frames;              // CV_8UC1
  std::vector<cv::Matx33d> curr_from_prev;  // [k] maps frame k-1 to k ([0] = identity)
  std::vector<cv::Rect2d> object_box;       // per frame (empty rect when no object)
};

inline Scene MakeScene(const SceneOptions& o) {
  Scene s;
  const cv::Size tex_size(o.frame.width * 2, o.frame.height * 2);
  const cv::Mat tex = o.featureless ? cv::Mat(tex_size, CV_8U, cv::Scalar(128))
                                    : MakeGroundTexture(tex_size, o.seed);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  cv::Matx33d prev_from_tex;
  for (int k = 0; k < o.frames; ++k) {
    // frame_from_tex: look at the texture centre, panning, rolling, zooming, slight tilt.
    const double a = o.rotate_rad * k, sc = 1.0 + o.zoom * k;
    const double cx = tex_size.width / 2.0 - o.frame.width / 2.0 + o.pan_px * k;
    const double cy = tex_size.height / 2.0 - o.frame.height / 2.0 + 0.4 * o.pan_px * k;
    const cv::Matx33d shift(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
    const cv::Point2d c(o.frame.width / 2.0, o.frame.height / 2.0);
    const cv::Matx33d to_c(1, 0, -c.x, 0, 1, -c.y, 0, 0, 1), from_c(1, 0, c.x, 0, 1, c.y, 0, 0, 1);
    const cv::Matx33d rot(sc * std::cos(a), -sc * std::sin(a), 0, sc * std::sin(a),
                          sc * std::cos(a), 0, 1e-6 * k, 0, 1);
    const cv::Matx33d frame_from_tex = from_c * rot * to_c * shift;
    cv::Mat f;
    cv::warpPerspective(tex, f, cv::Mat(frame_from_tex), o.frame, cv::INTER_LINEAR,
                        cv::BORDER_REFLECT);
    cv::Rect2d box;
    if (o.object) {
      const cv::Point2d p = o.object_start + o.object_velocity * k;
      box = cv::Rect2d(p.x - o.object_side_px / 2, p.y - o.object_side_px / 2, o.object_side_px,
                       o.object_side_px);
      cv::ellipse(f,
                  cv::RotatedRect(cv::Point2f(p),
                                  cv::Size2f(cv::Size2d(o.object_side_px, o.object_side_px)), 0),
                  cv::Scalar(o.object_grey), cv::FILLED, cv::LINE_AA);
    }
    if (o.noise_sigma > 0) {
      for (int r = 0; r < f.rows; ++r) {
        uchar* row = f.ptr<uchar>(r);
        for (int col = 0; col < f.cols; ++col)
          row[col] = cv::saturate_cast<uchar>(row[col] + o.noise_sigma * noise(rng));
      }
    }
    s.frames.push_back(f);
    s.object_box.push_back(box);
    if (k == 0) {
      s.curr_from_prev.push_back(cv::Matx33d::eye());
    } else {
      cv::Matx33d h = frame_from_tex * prev_from_tex.inv();
      h *= 1.0 / h(2, 2);
      s.curr_from_prev.push_back(h);
    }
    prev_from_tex = frame_from_tex;
  }
  return s;
}

}  // namespace aw::test
