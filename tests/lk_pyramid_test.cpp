// LkPyramid computes the LK derivatives only around the points' windows: where it computed
// them they must be OpenCV's, and LK on it must track exactly as on OpenCV's full pyramid.
#include "core/features/lk_pyramid.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace {

cv::Mat Textured(cv::Size size, cv::RNG* rng) {
  cv::Mat noise(size, CV_8UC1), smooth;
  rng->fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 2.0);
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  return smooth;
}

// Points anywhere, including on and just outside the image's edges and far outside.
std::vector<cv::Point2f> RandomPoints(cv::Size size, int n, cv::RNG* rng) {
  std::vector<cv::Point2f> pts;
  for (int i = 0; i < n; ++i)
    pts.emplace_back(rng->uniform(-30.f, size.width + 30.f),
                     rng->uniform(-30.f, size.height + 30.f));
  pts.emplace_back(0.f, 0.f);
  pts.emplace_back(size.width - 1.f, size.height - 1.f);
  pts.emplace_back(-1e7f, 5.f);
  return pts;
}

}  // namespace

TEST(LkPyramid, DerivativesAreOpenCvsInsideEveryWindowItComputed) {
  cv::RNG rng(99);
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(333, 217), cv::Size(97, 61)}) {
    const cv::Mat img = Textured(size, &rng);
    std::vector<cv::Mat> ref;
    const int win = 21, levels = 3;
    const int top = cv::buildOpticalFlowPyramid(img, ref, cv::Size(win, win), levels, true,
                                                cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, true);
    aw::LkPyramid pyr;
    pyr.Build(img, win, levels);
    ASSERT_EQ(pyr.num_levels(), top + 1);
    const std::vector<cv::Point2f> pts = RandomPoints(size, 40, &rng);
    pyr.EnsureDerivatives(pts, levels);
    long long full = 0;
    for (int l = 0; l <= top; ++l) {
      const cv::Mat& mine = pyr.lk_levels()[2 * static_cast<size_t>(l) + 1];
      const cv::Mat& theirs = ref[2 * static_cast<size_t>(l) + 1];
      ASSERT_EQ(mine.size(), theirs.size());
      // The level and its reflected border (LK reads the second image's border near edges).
      cv::Mat mine_img = pyr.image(l), ref_img = ref[2 * static_cast<size_t>(l)];
      mine_img.adjustROI(win, win, win, win);
      ref_img.adjustROI(win, win, win, win);
      ASSERT_EQ(mine_img.size(), ref_img.size()) << size << " level " << l;
      ASSERT_EQ(cv::countNonZero(mine_img != ref_img), 0) << size << " level " << l;
      full += static_cast<long long>(mine.total());
      const float half = (win - 1) * 0.5f, s = 1.0f / static_cast<float>(1 << l);
      for (const cv::Point2f& p : pts) {
        const int ix = cvFloor(p.x * s - half), iy = cvFloor(p.y * s - half);
        // What LK reads of the window, clipped to the level (outside it both are the 0 border).
        const cv::Rect read =
            cv::Rect(ix, iy, win + 1, win + 1) & cv::Rect(cv::Point(), mine.size());
        if (read.empty()) continue;
        cv::Mat diff;
        cv::compare(mine(read).reshape(1), theirs(read).reshape(1), diff, cv::CMP_NE);
        ASSERT_EQ(cv::countNonZero(diff), 0) << size << " level " << l << " at " << p;
      }
    }
    // Sparse points leave most of the derivative work undone.
    EXPECT_LT(pyr.computed_px(), full) << size;
  }
}

TEST(LkPyramid, LucasKanadeTracksExactlyAsOnOpenCvsFullPyramid) {
  cv::RNG rng(5);
  const cv::Size size(480, 360);
  const cv::Mat a = Textured(size, &rng);
  cv::Mat b;
  const cv::Matx23d m(std::cos(0.01), -std::sin(0.01), 2.3, std::sin(0.01), std::cos(0.01), -1.7);
  cv::warpAffine(a, b, m, size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const int win = 21, levels = 3;
  std::vector<cv::Mat> ref_a, ref_b;
  cv::buildOpticalFlowPyramid(a, ref_a, cv::Size(win, win), levels, true);
  cv::buildOpticalFlowPyramid(b, ref_b, cv::Size(win, win), levels, true);
  aw::LkPyramid pa, pb;
  pa.Build(a, win, levels);
  pb.Build(b, win, levels);
  const std::vector<cv::Point2f> pts = RandomPoints(size, 150, &rng);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  for (const int lk_levels : {levels, 0}) {
    std::vector<cv::Point2f> expected, ours;
    std::vector<uchar> st_expected, st_ours;
    cv::calcOpticalFlowPyrLK(ref_a, ref_b, pts, expected, st_expected, cv::noArray(),
                             cv::Size(win, win), lk_levels, crit);
    pa.EnsureDerivatives(pts, lk_levels);
    cv::calcOpticalFlowPyrLK(pa.lk_levels(), pb.lk_levels(), pts, ours, st_ours, cv::noArray(),
                             cv::Size(win, win), lk_levels, crit);
    ASSERT_EQ(st_ours, st_expected) << "levels " << lk_levels;
    int tracked = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!st_expected[i]) continue;
      ++tracked;
      EXPECT_EQ(ours[i].x, expected[i].x) << i;
      EXPECT_EQ(ours[i].y, expected[i].y) << i;
    }
    EXPECT_GT(tracked, 100);
  }
  // The other way (b's derivatives, from the forward results), as the forward-backward check
  // runs it, with initial flow.
  std::vector<cv::Point2f> fwd;
  std::vector<uchar> st;
  cv::calcOpticalFlowPyrLK(ref_a, ref_b, pts, fwd, st, cv::noArray(), cv::Size(win, win), levels,
                           crit);
  std::vector<cv::Point2f> back_expected = pts, back_ours = pts;
  std::vector<uchar> sb_expected, sb_ours;
  cv::calcOpticalFlowPyrLK(ref_b, ref_a, fwd, back_expected, sb_expected, cv::noArray(),
                           cv::Size(win, win), 0, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  pb.EnsureDerivatives(fwd, 0);
  cv::calcOpticalFlowPyrLK(pb.lk_levels(), pa.lk_levels(), fwd, back_ours, sb_ours, cv::noArray(),
                           cv::Size(win, win), 0, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  ASSERT_EQ(sb_ours, sb_expected);
  for (size_t i = 0; i < pts.size(); ++i)
    if (sb_expected[i]) {
      EXPECT_EQ(back_ours[i].x, back_expected[i].x) << i;
      EXPECT_EQ(back_ours[i].y, back_expected[i].y) << i;
    }
}

TEST(LkPyramid, ABuildForgetsTheLastImagesDerivatives) {
  cv::RNG rng(11);
  const cv::Size size(160, 120);
  const cv::Mat first = Textured(size, &rng), second = Textured(size, &rng);
  aw::LkPyramid pyr;
  pyr.Build(first, 15, 2);
  const std::vector<cv::Point2f> pts = {{80.f, 60.f}};
  pyr.EnsureDerivatives(pts, 2);
  const long long once = pyr.computed_px();
  EXPECT_GT(once, 0);
  pyr.EnsureDerivatives(pts, 2);  // already there: nothing more
  EXPECT_EQ(pyr.computed_px(), once);
  pyr.Build(second, 15, 2);  // same size, buffers reused: the derivatives must be recomputed
  EXPECT_EQ(pyr.computed_px(), 0);
  pyr.EnsureDerivatives(pts, 2);
  std::vector<cv::Mat> ref;
  cv::buildOpticalFlowPyramid(second, ref, cv::Size(15, 15), 2, true);
  const cv::Rect window(80 - 8, 60 - 8, 16, 16);
  cv::Mat diff;
  cv::compare(pyr.lk_levels()[1](window).reshape(1), ref[1](window).reshape(1), diff, cv::CMP_NE);
  EXPECT_EQ(cv::countNonZero(diff), 0);
}
