// Erosion and dilation of a sparse binary mask computed only near its set pixels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace aw {

// What SparseMorphology keeps between calls (no allocation once the frame size has been seen).
struct SparseMorphologyScratch {
  cv::Mat between;              // the result of one iteration when several are asked
  std::vector<int> first, end;  // per input row: the first set column and one past the last
  std::vector<cv::Rect> bands;  // the regions computed
};

// Exactly (byte for byte) cv::erode (op = cv::MORPH_ERODE) or cv::dilate (cv::MORPH_DILATE) of
// the CV_8UC1 image src (a whole image, not a view into a larger one) into *dst with `kernel`
// (centred anchor), `iterations` times, BORDER_CONSTANT with border value 0. Only the row bands
// within the kernel's reach of set pixels of src (and only their columns within reach) are
// computed; the rest of *dst is 0, which is what either operation gives there. *dst is created at
// src's size (it must not share src's data); iterations < 1 copies src.
void SparseMorphology(int op, const cv::Mat& src, const cv::Mat& kernel, int iterations,
                      cv::Mat* dst, SparseMorphologyScratch* scratch);

}  // namespace aw
