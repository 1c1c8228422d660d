#include "core/types/frame_result.hpp"

namespace aw {

const char* DiscardReasonName(DiscardReason r) {
  switch (r) {
    case DiscardReason::kLost:
      return "lost";
    case DiscardReason::kForwardBackward:
      return "forward_backward";
    case DiscardReason::kBorder:
      return "border";
  }
  return "unknown";
}

const char* HomographyStatusName(HomographyStatus s) {
  switch (s) {
    case HomographyStatus::kOk:
      return "ok";
    case HomographyStatus::kNotComputed:
      return "not_computed";
    case HomographyStatus::kTooFewMatches:
      return "too_few_matches";
    case HomographyStatus::kTooFewInliers:
      return "too_few_inliers";
    case HomographyStatus::kDegenerate:
      return "degenerate";
    case HomographyStatus::kImplausible:
      return "implausible";
  }
  return "unknown";
}

}  // namespace aw
