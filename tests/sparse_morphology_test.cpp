// SparseMorphology against cv::erode / cv::dilate on the whole image, byte for byte: sparse and
// dense masks, empty ones, blobs on the frame's borders, odd sizes, every kernel shape and
// several sizes and iteration counts.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/detect/sparse_morphology.hpp"

namespace {

cv::Mat RandomMask(cv::Size size, int blobs, cv::RNG* rng) {
  cv::Mat m(size, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(rng->uniform(-3, size.width + 3), rng->uniform(-3, size.height + 3));
    if (rng->uniform(0, 2))
      cv::circle(m, c, rng->uniform(0, 6), cv::Scalar(255), cv::FILLED);
    else
      m.at<uchar>(std::clamp(c.y, 0, size.height - 1), std::clamp(c.x, 0, size.width - 1)) = 255;
  }
  return m;
}

TEST(SparseMorphology, EqualsOpenCvOnTheWholeImage) {
  cv::RNG rng(20261213);
  aw::SparseMorphologyScratch scratch;
  cv::Mat out, ref;
  const int shapes[3] = {cv::MORPH_RECT, cv::MORPH_CROSS, cv::MORPH_ELLIPSE};
  int nonzero_results = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const cv::Size size(rng.uniform(1, 160), rng.uniform(1, 120));
    const int blobs = trial % 4 == 0 ? 0 : rng.uniform(1, trial % 3 == 0 ? 400 : 12);
    const cv::Mat src = RandomMask(size, blobs, &rng);
    const int shape = shapes[trial % 3];
    const int k = rng.uniform(1, 8);
    const cv::Mat kernel = cv::getStructuringElement(shape, cv::Size(k, k));
    const int iterations = rng.uniform(0, 4);
    for (const int op : {cv::MORPH_ERODE, cv::MORPH_DILATE}) {
      if (op == cv::MORPH_ERODE)
        cv::erode(src, ref, kernel, cv::Point(-1, -1), iterations, cv::BORDER_CONSTANT,
                  cv::Scalar(0));
      else
        cv::dilate(src, ref, kernel, cv::Point(-1, -1), iterations, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
      out = cv::Mat(size, CV_8UC1, cv::Scalar(77));  // stale content must be overwritten
      aw::SparseMorphology(op, src, kernel, iterations, &out, &scratch);
      ASSERT_EQ(out.size(), ref.size());
      ASSERT_EQ(cv::countNonZero(out != ref), 0)
          << "trial " << trial << " op " << op << " shape " << shape << " k " << k << " it "
          << iterations << " size " << size;
      if (cv::countNonZero(ref) > 0) ++nonzero_results;
    }
  }
  EXPECT_GT(nonzero_results, 100);  // the cases are not trivially empty
}

}  // namespace
