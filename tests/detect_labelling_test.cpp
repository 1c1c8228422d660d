// The detector labels only the bounding box of its mask; its detections must be exactly those
// of labelling the whole frame (same boxes, areas, centroids, mean differences, same order).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/detect/detector.hpp"

namespace {

// Textured ground, and the same ground with `blobs` bright and dark discs somewhere inside
// `region` (a spread of sizes: specks under min_area_px, touching pairs, large ones).
void MakePair(cv::Size size, cv::Rect region, int blobs, cv::RNG* rng, cv::Mat* prev,
              cv::Mat* curr) {
  cv::Mat noise(size, CV_8UC1);
  rng->fill(noise, cv::RNG::UNIFORM, 60, 200);
  cv::GaussianBlur(noise, *prev, cv::Size(0, 0), 2.0);
  *curr = prev->clone();
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(rng->uniform(region.x, region.x + region.width),
                      rng->uniform(region.y, region.y + region.height));
    cv::circle(*curr, c, rng->uniform(1, 9), cv::Scalar(rng->uniform(0, 2) ? 255 : 0), cv::FILLED);
  }
}

// Detects on the four cases (blobs over the whole frame, in an odd-placed corner region, in
// one thin band, none) and checks every detection against labelling the whole mask; returns how
// many detections were compared.
int CompareWithWholeFrameLabelling(bool erode_reconstruct) {
  cv::RNG rng(1213);
  const cv::Size size(320, 240);
  const cv::Rect regions[] = {
      {10, 10, 300, 220}, {201, 137, 90, 71}, {13, 91, 290, 7}, {40, 40, 1, 1}};
  const int blob_counts[] = {60, 25, 30, 0};
  int compared = 0;
  for (int k = 0; k < 4; ++k) {
    cv::Mat prev, curr;
    MakePair(size, regions[k], blob_counts[k], &rng, &prev, &curr);
    aw::HomographyResult h;
    h.ok = true;
    h.curr_from_prev = cv::Matx33d::eye();
    aw::DetectParams params;
    params.threshold_mode = aw::ThresholdMode::kFixed;
    params.erode_reconstruct = erode_reconstruct;
    aw::Detector detector;
    aw::DetectionFrame out;
    detector.Run(prev, curr, h, params, &out, nullptr);
    EXPECT_TRUE(out.ran);
    if (!out.ran) return compared;

    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(out.mask, labels, stats, centroids, 8, CV_32S);
    std::vector<aw::Detection> expected;
    for (int label = 1; label < n; ++label) {
      const int area = stats.at<int>(label, cv::CC_STAT_AREA);
      if (area < params.min_area_px || area > params.max_area_px) continue;
      const cv::Rect box(
          stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
          stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
      double sum = 0;
      for (int r = box.y; r < box.br().y; ++r)
        for (int c = box.x; c < box.br().x; ++c)
          if (labels.at<int>(r, c) == label) sum += out.diff.at<uchar>(r, c);
      aw::Detection d;
      d.bbox_px = cv::Rect2d(box);
      d.area_px = area;
      d.centroid_px = {centroids.at<double>(label, 0), centroids.at<double>(label, 1)};
      d.mean_diff = sum / area;
      expected.push_back(d);
    }
    // (dilation merges neighbouring discs: a few components per region at least)
    if (blob_counts[k] >= 25) {
      EXPECT_GE(expected.size(), 2u) << "case " << k;
    }
    if (blob_counts[k] == 0) {
      EXPECT_TRUE(expected.empty());
    }
    EXPECT_EQ(out.detections.size(), expected.size()) << "case " << k;
    if (out.detections.size() != expected.size()) return compared;
    for (size_t i = 0; i < expected.size(); ++i) {
      const aw::Detection &a = out.detections[i], &e = expected[i];
      EXPECT_EQ(a.bbox_px, e.bbox_px) << "case " << k << " #" << i;
      EXPECT_EQ(a.area_px, e.area_px);
      // Exactly equal, not just close: the detections must stay byte-identical.
      EXPECT_EQ(a.centroid_px.x, e.centroid_px.x);
      EXPECT_EQ(a.centroid_px.y, e.centroid_px.y);
      EXPECT_EQ(a.mean_diff, e.mean_diff);
      ++compared;
    }
  }
  return compared;
}

}  // namespace

// Plain erosion (the paper) and opening by reconstruction (the default), on the same discs.
TEST(DetectorLabelling, DetectionsEqualWholeFrameLabellingInOrder) {
  EXPECT_GE(CompareWithWholeFrameLabelling(false) + CompareWithWholeFrameLabelling(true), 30);
}
