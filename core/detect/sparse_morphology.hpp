// Erosion and dilation of a sparse binary mask computed only near its set pixels.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace aw {

// What SparseMorphology keeps between calls (no allocation once the frame size has been seen).
struct SparseMorphologyScratch {
  cv::Mat between;               // the result of one iteration when several are asked
  std::vector<int> first, end;   // per input row: the first set column and one past the last
  std::vector<cv::Rect> bands;   // the regions computed
  std::vector<cv::Point> stack;  // Reconstruct's flood fill
};

// Exactly (byte for byte) cv::erode (op = cv::MORPH_ERODE) or cv::dilate (cv::MORPH_DILATE) of
// the CV_8UC1 image src (a whole image, not a view into a larger one) into *dst with `kernel`
// (centred anchor), `iterations` times, BORDER_CONSTANT with border value 0. Only the row bands
// within the kernel's reach of set pixels of src (and only their columns within reach) are
// computed; the rest of *dst is 0, which is what either operation gives there. *dst is created at
// src's size (it must not share src's data); iterations < 1 copies src.
void SparseMorphology(int op, const cv::Mat& src, const cv::Mat& kernel, int iterations,
                      cv::Mat* dst, SparseMorphologyScratch* scratch);

// Morphological reconstruction by dilation of `marker` under `mask` (both CV_8UC1, one size,
// 0 or non-zero): *dst (255 / 0, created at mask's size, sharing neither's data) holds the
// 8-connected components of mask that contain a set pixel of marker, whole; every other pixel
// is 0. With marker = the erosion of mask this is the opening by reconstruction: erosion decides
// which components survive, not how much of each.
void Reconstruct(const cv::Mat& marker, const cv::Mat& mask, cv::Mat* dst,
                 SparseMorphologyScratch* scratch);

}  // namespace aw
