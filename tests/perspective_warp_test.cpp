// PerspectiveWarp must give exactly cv::warpPerspective's bytes (INTER_LINEAR, constant 0
// border), so the fused difference pass changes no detection.
#include "core/detect/perspective_warp.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <string>

namespace {

cv::Mat TexturedImage(cv::Size size, cv::RNG* rng) {
  cv::Mat noise(size, CV_8UC1);
  rng->fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 1.5);
  // Full-range edges and flat saturated patches next to the smooth texture.
  cv::rectangle(smooth, cv::Rect(size.width / 4, size.height / 3, size.width / 5, size.height / 6),
                cv::Scalar(255), cv::FILLED);
  cv::circle(smooth, cv::Point(size.width * 2 / 3, size.height / 2), size.height / 8, cv::Scalar(0),
             cv::FILLED);
  return smooth;
}

// Camera-motion-like homographies: shifts, small rotations and zooms, perspective terms.
cv::Matx33d RandomHomography(cv::Size size, cv::RNG* rng, double scale) {
  const double a = rng->uniform(-0.05, 0.05) * scale;
  const double s = 1.0 + rng->uniform(-0.04, 0.04) * scale;
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  cv::Matx33d h(s * std::cos(a), -s * std::sin(a), 0, s * std::sin(a), s * std::cos(a), 0,
                rng->uniform(-4e-5, 4e-5) * scale, rng->uniform(-4e-5, 4e-5) * scale, 1);
  const cv::Matx33d to_centre(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
  const cv::Matx33d back(1, 0, cx + rng->uniform(-12.0, 12.0) * scale, 0, 1,
                         cy + rng->uniform(-12.0, 12.0) * scale, 0, 0, 1);
  return back * h * to_centre;
}

// Runs `body` once per instruction-set limit of the warp's vector paths (each path up to what
// this CPU has), restoring the default after.
template <typename Body>
void ForEachWarpIsa(const Body& body) {
  for (const aw::WarpIsa isa :
       {aw::WarpIsa::kBaseline, aw::WarpIsa::kAvx, aw::WarpIsa::kAvx2, aw::WarpIsa::kAvx512}) {
    SCOPED_TRACE("isa limit " + std::to_string(static_cast<int>(isa)));
    const aw::WarpIsa before = aw::LimitWarpIsa(isa);
    body();
    aw::LimitWarpIsa(before);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

int CountDifferent(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d);
}

}  // namespace

// Every vector path (see ForEachWarpIsa): the gather-free sampler takes groups of pixels that
// share a source row and span at most 15 source bytes, and hands the others (a row crossing, a
// zoom out by more than 2, the border) to the gather one.
TEST(PerspectiveWarp, MatchesOpenCvWarpPerspectiveByteForByte) {
  ForEachWarpIsa([] {
    cv::RNG rng(20261213);
    const cv::Size sizes[] = {{640, 480}, {1280, 720}, {97, 53}, {200, 9}, {33, 300}};
    int cases = 0;
    for (const cv::Size size : sizes) {
      const cv::Mat src = TexturedImage(size, &rng);
      for (int k = 0; k < 8; ++k) {
        // Identity, sub-pixel shifts (weights exactly at 0 and at half), zooms out by 2 (source
        // columns 2 px apart: a group of 8 spans 14 + 1 bytes) and by 1 / 0.45 (it does not fit),
        // then random motions of growing size (large ones push the border deep into the frame).
        const cv::Matx33d to_centre(1, 0, -size.width / 2.0, 0, 1, -size.height / 2.0, 0, 0, 1);
        const cv::Matx33d back(1, 0, size.width / 2.0, 0, 1, size.height / 2.0, 0, 0, 1);
        cv::Matx33d h = cv::Matx33d::eye();
        if (k == 1) h = cv::Matx33d(1, 0, 0.5, 0, 1, -0.25, 0, 0, 1);
        if (k == 2) h = back * cv::Matx33d(0.5, 0, 0, 0, 0.5, 0, 0, 0, 1) * to_centre;
        if (k == 3) h = back * cv::Matx33d(0.45, 0, 0.3, 0, 0.45, 0, 0, 0, 1) * to_centre;
        if (k >= 4) h = RandomHomography(size, &rng, k - 3.0);
        cv::Mat expected, ours;
        cv::warpPerspective(src, expected, cv::Mat(h), size, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                            cv::Scalar(0));
        aw::WarpPerspectiveExact(src, h, size, &ours);
        ASSERT_EQ(CountDifferent(expected, ours), 0) << size << " case " << k << " h " << h;
        // Single pixels and partial rows give the same values as the full row.
        const aw::PerspectiveWarp warp(src, h, size);
        for (int i = 0; i < 200; ++i) {
          const int x = rng.uniform(0, size.width), y = rng.uniform(0, size.height);
          ASSERT_EQ(warp.At(x, y), expected.at<uchar>(y, x)) << x << "," << y;
        }
        const int y = size.height / 2, x0 = size.width / 3, x1 = size.width - 1;
        std::vector<uchar> row(static_cast<size_t>(x1 - x0));
        warp.Row(y, x0, x1, row.data());
        for (int x = x0; x < x1; ++x)
          ASSERT_EQ(row[static_cast<size_t>(x - x0)], expected.at<uchar>(y, x)) << x;
        ++cases;
      }
    }
    EXPECT_EQ(cases, 40);
  });
}

TEST(PerspectiveWarp, AHomographyMappingEverythingOutsideGivesZeros) {
  cv::RNG rng(7);
  const cv::Mat src = TexturedImage({160, 120}, &rng);
  const cv::Matx33d far(1, 0, 5000, 0, 1, -3000, 0, 0, 1);
  cv::Mat ours;
  aw::WarpPerspectiveExact(src, far, src.size(), &ours);
  EXPECT_EQ(cv::countNonZero(ours), 0);
}

// The vector sampler reads 4 bytes around each neighbourhood: on a source view inside a larger
// image (rows padded by the parent) and on sources only 2 px high or wide it must still give
// warpPerspective's bytes, and read nothing outside the image (ASan checks that part).
TEST(PerspectiveWarp, MatchesOpenCvOnViewsAndTwoPixelSources) {
  ForEachWarpIsa([] {
    cv::RNG rng(42);
    const cv::Mat parent = TexturedImage({300, 200}, &rng);
    const cv::Mat sources[] = {parent(cv::Rect(37, 21, 181, 143)), TexturedImage({150, 2}, &rng),
                               TexturedImage({2, 90}, &rng), TexturedImage({64, 3}, &rng)};
    for (const cv::Mat& src : sources) {
      for (int k = 0; k < 4; ++k) {
        const cv::Matx33d h = k == 0 ? cv::Matx33d(1, 0, 0.4, 0, 1, 0.3, 0, 0, 1)
                                     : RandomHomography(src.size(), &rng, k);
        cv::Mat expected, ours;
        cv::warpPerspective(src, expected, cv::Mat(h), src.size(), cv::INTER_LINEAR,
                            cv::BORDER_CONSTANT, cv::Scalar(0));
        aw::WarpPerspectiveExact(src, h, src.size(), &ours);
        ASSERT_EQ(CountDifferent(expected, ours), 0) << src.size() << " case " << k << " h " << h;
      }
    }
  });
}
