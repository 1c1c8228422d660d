// Golden images of views rendered headless: compare with tests/golden/NAME, or write it when
// AW_UPDATE_GOLDEN is set (then the test is skipped; look at the image before committing).
// Tolerance: mean absolute difference <= 0.5 grey levels per channel and < 0.2 % of pixels off
// by more than 24 (llvmpipe versions may rasterise anti-aliased edges differently).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tests/test_support.hpp"

namespace aw::test {

inline void ExpectMatchesGolden(const cv::Mat& bgr, const std::string& name) {
  const std::string golden = TestDataDir() + "/golden/" + name;
  if (std::getenv("AW_UPDATE_GOLDEN") != nullptr) {
    ASSERT_TRUE(cv::imwrite(golden, bgr));
    GTEST_SKIP() << "wrote " << golden;
  }
  const cv::Mat want = cv::imread(golden, cv::IMREAD_COLOR);
  ASSERT_FALSE(want.empty()) << golden << " missing: run with AW_UPDATE_GOLDEN=1 once";
  ASSERT_EQ(want.size(), bgr.size());
  cv::Mat diff;
  cv::absdiff(want, bgr, diff);
  const cv::Scalar m = cv::mean(diff);
  EXPECT_LE((m[0] + m[1] + m[2]) / 3.0, 0.5) << name;
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::countNonZero(gray > 24), static_cast<int>(0.002 * gray.total())) << name;
}

}  // namespace aw::test
