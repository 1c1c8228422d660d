// SparseMorphology against cv::erode / cv::dilate on the whole image, byte for byte: sparse and
// dense masks, empty ones, blobs on the frame's borders, odd sizes, every kernel shape and
// several sizes and iteration counts. Reconstruct against a reference built on
// cv::connectedComponents.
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

// The components of mask (8-connected) holding a marker pixel, by OpenCV's labelling.
cv::Mat ReferenceReconstruction(const cv::Mat& marker, const cv::Mat& mask) {
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<char> keep(static_cast<size_t>(n), 0);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (marker.at<uchar>(y, x)) keep[static_cast<size_t>(labels.at<int>(y, x))] = 1;
  keep[0] = 0;
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (keep[static_cast<size_t>(labels.at<int>(y, x))]) out.at<uchar>(y, x) = 255;
  return out;
}

TEST(Reconstruct, KeepsWholeTheComponentsThatHoldAMarkerPixel) {
  cv::RNG rng(20261214);
  aw::SparseMorphologyScratch scratch;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  int partial = 0;  // cases where the reconstruction differs from both the mask and the marker
  for (int trial = 0; trial < 100; ++trial) {
    const cv::Size size(rng.uniform(1, 160), rng.uniform(1, 120));
    cv::Mat mask = RandomMask(size, trial % 5 == 0 ? 0 : rng.uniform(1, 60), &rng);
    // Thin lines (wings) joined to some blobs: erosion removes them, reconstruction must not.
    for (int i = 0; i < 6; ++i)
      cv::line(mask, {rng.uniform(0, size.width), rng.uniform(0, size.height)},
               {rng.uniform(0, size.width), rng.uniform(0, size.height)}, cv::Scalar(255), 1);
    cv::Mat marker;
    cv::erode(mask, marker, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (trial % 7 == 0)  // marker pixels outside the mask seed nothing
      marker.setTo(cv::Scalar(255), RandomMask(size, 5, &rng) & ~mask);
    cv::Mat out(size, CV_8UC1, cv::Scalar(77));  // stale content must be overwritten
    aw::Reconstruct(marker, mask, &out, &scratch);
    const cv::Mat ref = ReferenceReconstruction(marker & mask, mask);
    ASSERT_EQ(cv::countNonZero(out != ref), 0) << "trial " << trial << " size " << size;
    if (cv::countNonZero(ref != mask) > 0 && cv::countNonZero(ref != (marker & mask)) > 0)
      ++partial;
  }
  EXPECT_GT(partial, 30);
}

TEST(Reconstruct, WorksOnViewsIntoALargerImage) {
  cv::Mat big_mask(50, 60, CV_8UC1, cv::Scalar(0)), big_marker(50, 60, CV_8UC1, cv::Scalar(0));
  cv::line(big_mask, {5, 20}, {55, 20}, cv::Scalar(255), 1);  // crosses the view's edges
  cv::line(big_mask, {30, 2}, {30, 10}, cv::Scalar(255), 1);  // no marker
  big_marker.at<uchar>(20, 30) = 255;
  const cv::Rect view(10, 0, 40, 50);
  aw::SparseMorphologyScratch scratch;
  cv::Mat out;
  aw::Reconstruct(big_marker(view), big_mask(view), &out, &scratch);
  EXPECT_EQ(cv::countNonZero(out), 40);  // the line across the whole view, nothing else
  EXPECT_EQ(cv::countNonZero(out.row(20)), 40);
}

}  // namespace
