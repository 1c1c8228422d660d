#include "core/track/tracker.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/track/assignment.hpp"
#include "core/track/fragments.hpp"
#include "core/track/hypothesis.hpp"

namespace aw {

std::string FailedWarningTests(const WarningTests& t, WarningDecision decision) {
  std::string out;
  auto add = [&](bool needed, bool holds, const char* name) {
    if (!needed || holds) return;
    if (!out.empty()) out += '|';
    out += name;
  };
  add(true, t.shown, "shown");
  add(decision == WarningDecision::kPaper, t.probability, "probability");
  add(decision == WarningDecision::kCollision, t.collision, "collision");
  return out;
}

std::vector<WarningTestLine> DescribeWarningTests(const TrackReport& r, const Params& p) {
  const WarningParams& w = p.warning;
  const WarningTests& t = r.warning_tests;
  const bool paper = w.decision == WarningDecision::kPaper;
  std::vector<WarningTestLine> out;
  char b[200];
  auto add = [&](const char* name, bool used, bool holds) {
    out.push_back({name, used, holds, b});
  };
  if (r.state != TrackState::kConfirmed && r.state != TrackState::kCoasting)
    std::snprintf(b, sizeof b, "%s (only confirmed or coasting tracks are shown)",
                  TrackStateName(r.state));
  else if (!std::isfinite(r.show_hit_ratio))
    std::snprintf(b, sizeof b, "confirmed or coasting (track.show_window_frames off)");
  else
    std::snprintf(b, sizeof b, "detected in %.2f of its last %d frames (>= %.2f)", r.show_hit_ratio,
                  r.show_frames, p.track.show_min_hit_ratio);
  add("shown", true, t.shown);
  std::snprintf(b, sizeof b, "p %.3f (> %.2f)", r.probability, w.probability_threshold);
  add("probability", paper, t.probability);
  const CollisionParams& c = p.collision;
  if (paper)
    std::snprintf(b, sizeof b, "off (warning.decision = paper)");
  else if (!std::isfinite(r.p_warn))
    std::snprintf(b, sizeof b, "no estimate yet (needs %d measured boxes)", c.min_measurements);
  else
    std::snprintf(b, sizeof b,
                  "p_warn %.3f (>= %.2f): P(tau <= %.1f s, miss <= %.1f) %.3f; tau %.2f +- %.2f s, "
                  "miss %.1f +- %.1f sizes",
                  r.p_warn, c.p_star, c.alert_horizon_s, c.max_miss_sizes, r.p_collision, r.ttc_s,
                  r.ttc_sigma_s, r.miss_sizes, r.miss_sigma_sizes);
  add("collision", !paper, t.collision);
  return out;
}

const char* TrackStateName(TrackState s) {
  switch (s) {
    case TrackState::kTentative:
      return "tentative";
    case TrackState::kConfirmed:
      return "confirmed";
    case TrackState::kCoasting:
      return "coasting";
    case TrackState::kDeleted:
      return "deleted";
  }
  return "unknown";
}

namespace {

double AreaOf(const Detection& d) {
  return d.area_px > 0 ? d.area_px : d.bbox_px.width * d.bbox_px.height;
}

cv::Point2d CentreOf(const Detection& d) {
  return {d.bbox_px.x + d.bbox_px.width / 2.0, d.bbox_px.y + d.bbox_px.height / 2.0};
}

}  // namespace

Tracker::Tracker(const Params& params) : params_(params) {}

Tracker::Track Tracker::NewTrack(const Detection& d, int frame) {
  Track t;
  t.id = next_id_++;
  t.first_frame = frame;
  t.detections = 1;
  t.consecutive_hits = 1;
  t.last_meas = MeasFromRect(d.bbox_px);
  t.kf = KalmanBox(t.last_meas, params_.kalman);
  t.last_box_px = d.bbox_px;
  t.ref_centre_px = CentreOf(d);
  t.last_area_px = t.first_area_px = AreaOf(d);
  // First detection: p_obj = 0.5 and no connection term (p_con = p_ref contributes 0).
  t.log_likelihood = UpdateLogLikelihood(
      0.0, {HypothesisTerm{params_.hypothesis.reference_probability, 0.5}}, params_.hypothesis);
  t.hit_bits = 1;
  t.frames_alive = 1;
  if (params_.track.ghost_radius_rel > 0) t.recent_boxes_px.emplace_back(frame, d.bbox_px);
  t.state = (!params_.track.lifecycle || params_.track.confirm_hits > 1) ? TrackState::kTentative
                                                                         : TrackState::kConfirmed;
  return t;
}

// A box of this size moved by `shift` is clear of its old place along at least one axis by
// `rel` times its extent there.
static bool Apart(const cv::Point2d& shift, const cv::Rect2d& box, double rel) {
  return std::abs(shift.x) >= rel * box.width || std::abs(shift.y) >= rel * box.height;
}

std::vector<char> Tracker::GhostDetections(const std::vector<Detection>& input,
                                           int frame_index) const {
  std::vector<char> ghost(input.size(), 0);
  const double r = params_.track.ghost_radius_rel;
  if (r <= 0 || input.empty()) return ghost;
  const int n = params_.baseline.frames;
  const int base_frame = frame_index - n;
  for (const Track& t : tracks_) {
    const cv::Rect2d pred = t.kf.Box();
    const cv::Point2d pred_c(pred.x + pred.width / 2, pred.y + pred.height / 2);
    // Pair rule: of two detections near a moving track, one n frames of the track's velocity
    // behind the other is the ghost (this needs no clean history: a track whose object and
    // ghost were one blob until now has only union boxes in it).
    if (t.velocity_init && t.detections >= 2) {
      const cv::Point2d shift(n * t.kf.state()(1), n * t.kf.state()(3));
      const double reach = std::max(pred.width, pred.height) + cv::norm(shift);
      for (size_t a = 0; a < input.size(); ++a) {
        const cv::Point2d ca = CentreOf(input[a]);
        if (cv::norm(ca - pred_c) > reach) continue;
        for (size_t b = 0; b < input.size(); ++b) {
          if (b == a) continue;
          const cv::Rect2d& bb = input[b].bbox_px;
          const double side = std::max(bb.width, bb.height);
          if (!Apart(shift, bb, 2 * r)) continue;  // would be one blob with its object
          const cv::Point2d cb = CentreOf(input[b]);
          if (cv::norm(cb - (ca - shift)) <= r * side) ghost[b] = 1;
        }
      }
    }
    for (const auto& [frame, box] : t.recent_boxes_px) {
      if (frame != base_frame) continue;
      const double side = std::max(box.width, box.height);
      const cv::Point2d old_c(box.x + box.width / 2, box.y + box.height / 2);
      if (!Apart(pred_c - old_c, box, r)) break;  // not moved from it: no separate ghost
      for (size_t k = 0; k < input.size(); ++k) {
        const cv::Point2d c = CentreOf(input[k]);
        const double d_old = cv::norm(c - old_c);
        if (d_old <= r * side && d_old < cv::norm(c - pred_c)) ghost[k] = 1;
      }
      break;
    }
  }
  return ghost;
}

double Tracker::MatchDistancePx(int misses) const {
  return params_.track.max_match_distance_px + params_.track.coast_gate_px_per_frame * misses;
}

bool Tracker::InGate(const Track& t, const Detection& d) const {
  const TrackParams& tp = params_.track;
  const cv::Point2d dc = CentreOf(d);
  if (tp.association == AssociationMode::kNearest) {
    const cv::Point2d ref =
        t.misses == 0 ? t.ref_centre_px : cv::Point2d(t.kf.Centre()(0), t.kf.Centre()(1));
    return cv::norm(dc - ref) <= MatchDistancePx(t.misses);
  }
  const Eigen::Vector2d c = t.kf.Centre();
  const Eigen::Vector2d r(dc.x - c(0), dc.y - c(1));
  if (r.norm() > MatchDistancePx(t.misses)) return false;
  const Eigen::Matrix2d S_inv =
      t.kf.CentreInnovationCov(params_.kalman, d.bbox_px.width, d.bbox_px.height).inverse();
  if (r.dot(S_inv * r) > tp.gate_mahalanobis_sq) return false;
  const cv::Rect2d pred = t.kf.Box();
  const double pred_area = std::max(pred.width * pred.height, 1.0);
  const double area = std::max(d.bbox_px.width * d.bbox_px.height, 1.0);
  return std::max(area / pred_area, pred_area / area) <= tp.max_area_ratio;
}

void Tracker::Associate(FrameWork* w) const {
  const TrackParams& tp = params_.track;
  const std::vector<Measurement>& meas = w->meas;
  const size_t nt = tracks_.size(), nd = meas.size();
  if (nt == 0 || nd == 0) return;
  std::vector<int> track_to_meas;
  if (tp.association == AssociationMode::kNearest) {
    // Greedy nearest neighbour on centre distance from the last detection (or the prediction
    // of a coasting track); pairs taken in increasing distance, so each accepted pair is the
    // mutual nearest among what is left (assumption 2).
    std::vector<CostPair> pairs;
    for (size_t i = 0; i < nt; ++i) {
      const Track& t = tracks_[i];
      const cv::Point2d ref =
          t.misses == 0 ? t.ref_centre_px : cv::Point2d(t.kf.Centre()(0), t.kf.Centre()(1));
      for (size_t k = 0; k < nd; ++k) {
        const double d = cv::norm(CentreOf(meas[k].det) - ref);
        const bool own = meas[k].owner == static_cast<int>(i);
        if (meas[k].owner >= 0 && !own) continue;
        if (own || d <= MatchDistancePx(t.misses)) pairs.push_back({d, i, k});
      }
    }
    track_to_meas = GreedyAssignment(std::move(pairs), nt, nd);
  } else {
    CostMatrix cm;
    cm.rows = static_cast<int>(nt);
    cm.cols = static_cast<int>(nd);
    cm.cost.assign(nt * nd, kForbiddenCost);
    for (size_t i = 0; i < nt; ++i)
      for (size_t k = 0; k < nd; ++k)
        cm.at(static_cast<int>(i), static_cast<int>(k)) =
            GatedCost(tracks_[i], meas[k], static_cast<int>(i));
    track_to_meas = SolveAssignment(cm);
  }
  for (size_t i = 0; i < nt; ++i) {
    const int k = track_to_meas[i];
    w->slots[i].meas = k;
    if (k >= 0) w->meas[static_cast<size_t>(k)].taken = true;
  }
}

double Tracker::GatedCost(const Track& t, const Measurement& m, int track_index) const {
  const TrackParams& tp = params_.track;
  // A fragment group lies inside its owner's grown predicted box: that is its gate.
  const bool own = m.owner == track_index;
  if (m.owner >= 0 && !own) return kForbiddenCost;
  const Eigen::Vector2d c = t.kf.Centre();
  const cv::Point2d dc = CentreOf(m.det);
  const Eigen::Vector2d r(dc.x - c(0), dc.y - c(1));
  const Eigen::Matrix2d S_inv =
      t.kf.CentreInnovationCov(params_.kalman, m.det.bbox_px.width, m.det.bbox_px.height).inverse();
  const double m2 = r.dot(S_inv * r);
  if (own) return m2;
  if (r.norm() > MatchDistancePx(t.misses)) return kForbiddenCost;
  if (m2 > tp.gate_mahalanobis_sq) return kForbiddenCost;
  const cv::Rect2d pred = t.kf.Box();
  const double pred_area = std::max(pred.width * pred.height, 1.0);
  const double area = std::max(m.det.bbox_px.width * m.det.bbox_px.height, 1.0);
  if (std::max(area / pred_area, pred_area / area) > tp.max_area_ratio) return kForbiddenCost;
  return m2;
}

namespace {
// Detections among the last n frames of a track's hit_bits (n <= 64).
int RecentHits(uint64_t hit_bits, int n) {
  const uint64_t mask = n >= 64 ? ~uint64_t{0} : ((uint64_t{1} << n) - 1);
  return std::popcount(hit_bits & mask);
}
}  // namespace

bool Tracker::Shown(const Track& t) const {
  if (t.state != TrackState::kConfirmed && t.state != TrackState::kCoasting) return false;
  const int n = ShowFrames(t);  // 0 when the window is off
  if (n <= 0) return true;
  return RecentHits(t.hit_bits, n) >= params_.track.show_min_hit_ratio * n;
}

int Tracker::ShowFrames(const Track& t) const {
  return std::max(0, std::min(t.frames_alive, params_.track.show_window_frames));
}

WarningTests Tracker::EvaluateWarningTests(const Track& t, double probability) const {
  WarningTests r;
  r.shown = Shown(t);
  r.probability = probability > params_.warning.probability_threshold;
  return r;
}

TrackReport Tracker::Report(const Track& t, const WarningVerdict& v, bool had_prev,
                            const cv::Rect2d& prev_box, const Measurement* m) const {
  TrackReport r;
  r.id = t.id;
  r.state = t.state;
  r.first_frame = t.first_frame;
  r.detections = t.detections;
  r.has_prev_box = had_prev;
  r.prev_box_px = prev_box;
  r.has_detection = m != nullptr;
  r.detection_index = m ? m->input_index : -1;
  if (m) r.detection_box_px = m->det.bbox_px;
  r.detection_weak = m && m->weak;
  r.detection_tbd = m && m->tbd;
  if (r.detection_tbd) r.tbd_statistic = m->tbd_statistic;
  r.kalman_box_px = t.kf.Box();
  r.log_likelihood = t.log_likelihood;
  r.probability = ApproachProbability(t.log_likelihood, params_.hypothesis);
  r.area_growth = t.first_area_px > 0 ? t.last_area_px / t.first_area_px : 1.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.shown = v.tests.shown;
  r.show_frames = ShowFrames(t);
  r.show_hit_ratio =
      r.show_frames > 0 ? static_cast<double>(RecentHits(t.hit_bits, r.show_frames)) / r.show_frames
                        : nan;
  if (v.collision.ok) {
    r.ttc_s = v.collision.ttc_s;
    r.ttc_sigma_s = v.collision.ttc_sigma_s;
    r.miss_sizes = v.collision.miss_sizes;
    r.miss_sigma_sizes = v.collision.miss_sigma_sizes;
    r.p_collision = v.collision.p_collision;
    r.p_warn = v.p_warn;
  }
  r.warning_tests = v.tests;
  r.warning_blocked_by = FailedWarningTests(r.warning_tests, params_.warning.decision);
  r.warning = t.warning;
  r.first_warning_frame = t.first_warning_frame;
  return r;
}

TrackFrame Tracker::Step(const TrackerInput& in) {
  TakeFrameSize(in);
  AdvanceCamera(in);
  ForgetDead(in.frame_index);
  CarryAll(in);
  FrameWork w;
  Measure(in, &w);
  Associate(&w);
  Rebirth(&w);
  TakeWeak(in.weak_detections, nullptr, params_.track.weak_max_per_frame, false, &w);
  TakeWeak(in.tbd_detections, in.tbd_statistics, 0, true, &w);
  w.out.frame_index = in.frame_index;
  w.out.time_s = in.time_s;
  w.next.reserve(tracks_.size() + w.strong_count);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    const int k = w.slots[i].meas;
    const cv::Rect2d prev_box = t.last_box_px;
    t.hit_bits = (t.hit_bits << 1) | (k >= 0 ? 1u : 0u);
    ++t.frames_alive;
    if (k < 0)
      Miss(i, prev_box, in, &w);
    else
      Hit(t, prev_box, static_cast<size_t>(k), in, &w);
  }
  Birth(in, &w);
  tracks_ = std::move(w.next);
  std::sort(w.out.tracks.begin(), w.out.tracks.end(),
            [](const TrackReport& a, const TrackReport& b) { return a.id < b.id; });
  for (const TrackReport& r : w.out.tracks)
    if (r.warning) ++w.out.warnings;
  return std::move(w.out);
}

void Tracker::TakeFrameSize(const TrackerInput& in) {
  if (in.frame_size_px.width > 0 && in.frame_size_px.height > 0) frame_size_ = in.frame_size_px;
}

void Tracker::AdvanceCamera(const TrackerInput& in) {
  if (params_.warning.decision != WarningDecision::kCollision || frame_size_.empty()) return;
  if (frame_size_ != camera_size_) {
    camera_size_ = frame_size_;
    camera_k_ = IntrinsicsFromFov(camera_size_, params_.collision.hfov_deg);
  }
  if (in.homography_ok) orientation_.Advance(in.curr_from_prev, camera_k_, camera_size_);
}

void Tracker::StepCollision(Track& t, const Measurement* m, const TrackerInput& in) const {
  if (camera_size_.empty()) return;
  if (!t.collision_ready) {
    t.collision = CollisionFilter(params_.collision, camera_k_, camera_size_);
    t.collision_ready = true;
  } else {
    t.collision.Predict(in.time_s - t.collision_time_s);
  }
  t.collision_time_s = in.time_s;
  if (m && !m->weak)
    t.collision.Update(m->det.bbox_px, orientation_.ref_from_cam(),
                       in.homography_ok ? in.curr_from_prev : cv::Matx33d::eye());
}

void Tracker::ForgetDead(int frame_index) {
  dead_.erase(std::remove_if(dead_.begin(), dead_.end(),
                             [&](const Track& t) {
                               return frame_index - t.deleted_frame > params_.track.rebirth_frames;
                             }),
              dead_.end());
  for (Track& t : dead_) ++t.misses;
}

void Tracker::Carry(Track& t, const TrackerInput& in) const {
  if (in.homography_ok) {
    for (auto& fb : t.recent_boxes_px) {
      const cv::Point2d c = MapPoint(
          in.curr_from_prev,
          cv::Point2d(fb.second.x + fb.second.width / 2, fb.second.y + fb.second.height / 2));
      fb.second.x = c.x - fb.second.width / 2;
      fb.second.y = c.y - fb.second.height / 2;
    }
    if (params_.track.camera_compensation) {
      t.kf.ApplyHomography(in.curr_from_prev);
      t.ref_centre_px = MapPoint(in.curr_from_prev, t.ref_centre_px);
    }
  }
  t.kf.Predict(params_.kalman);
}

void Tracker::CarryAll(const TrackerInput& in) {
  for (Track& t : tracks_) {
    while (!t.recent_boxes_px.empty() &&
           t.recent_boxes_px.front().first < in.frame_index - params_.baseline.frames)
      t.recent_boxes_px.pop_front();
    Carry(t, in);
  }
  for (Track& t : dead_) Carry(t, in);
}

void Tracker::Measure(const TrackerInput& in, FrameWork* w) const {
  static const std::vector<Detection> kNone;
  const std::vector<Detection>& all_input = in.detections ? *in.detections : kNone;
  const TrackParams& tp = params_.track;
  // The input without the tracks' ghosts; input_of maps back to the input's indices.
  std::vector<Detection> input;
  std::vector<int> input_of;
  const std::vector<char> ghost = GhostDetections(all_input, in.frame_index);
  for (size_t k = 0; k < all_input.size(); ++k) {
    if (ghost[k]) {
      ++w->out.ghosts;
      continue;
    }
    input.push_back(all_input[k]);
    input_of.push_back(static_cast<int>(k));
  }
  w->slots.resize(tracks_.size());
  for (size_t i = 0; i < tracks_.size(); ++i) {
    w->slots[i].pred_px = tracks_[i].kf.Box();
    w->slots[i].claims =
        tracks_[i].state == TrackState::kConfirmed || tracks_[i].state == TrackState::kCoasting;
  }
  // Fragment grouping (core/track/fragments.hpp): the measurements are the groups.
  const bool grouping = tp.group_margin_rel > 0;
  if (grouping && !input.empty()) {
    std::vector<cv::Rect2d> claim_px(tracks_.size());
    for (size_t i = 0; i < tracks_.size(); ++i)
      if (w->slots[i].claims) claim_px[i] = w->slots[i].pred_px;
    for (FragmentGroup& g :
         GroupFragments(input, claim_px, tp.group_margin_rel, tp.max_area_ratio)) {
      Measurement m;
      m.det = g.merged;
      m.input_index = input_of[static_cast<size_t>(g.largest_piece)];
      m.owner = g.pieces.size() > 1 ? g.owner : -1;
      w->meas.push_back(std::move(m));
    }
  } else {
    for (size_t k = 0; k < input.size(); ++k) {
      Measurement m;
      m.det = input[k];
      m.input_index = input_of[k];
      w->meas.push_back(std::move(m));
    }
  }
  w->strong_count = w->meas.size();
}

void Tracker::Rebirth(FrameWork* w) {
  if (dead_.empty()) return;
  const size_t nd = dead_.size(), nm = w->meas.size();
  std::vector<int> dead_meas(nd, -1), meas_count(nm, 0), dead_count(nd, 0);
  for (size_t i = 0; i < nd; ++i)
    for (size_t k = 0; k < nm; ++k) {
      const Measurement& m = w->meas[k];
      if (!m.taken && m.owner < 0 && InGate(dead_[i], m.det)) {
        ++dead_count[i];
        ++meas_count[k];
        dead_meas[i] = static_cast<int>(k);
      }
    }
  std::vector<Track> still_dead;
  for (size_t i = 0; i < nd; ++i) {
    const int k = dead_meas[i];
    if (dead_count[i] == 1 && meas_count[static_cast<size_t>(k)] == 1) {
      Track t = std::move(dead_[i]);
      t.state = t.was_confirmed ? TrackState::kCoasting : TrackState::kTentative;
      t.deleted_frame = -1;
      Slot slot;
      slot.pred_px = t.kf.Box();
      slot.meas = k;
      w->slots.push_back(slot);
      w->meas[static_cast<size_t>(k)].taken = true;
      tracks_.push_back(std::move(t));
    } else {
      still_dead.push_back(std::move(dead_[i]));
    }
  }
  dead_ = std::move(still_dead);
}

void Tracker::TakeWeak(const std::vector<Detection>* weak_in, const std::vector<double>* statistics,
                       int max_per_frame, bool tbd, FrameWork* w) const {
  if (!weak_in || weak_in->empty() ||
      (max_per_frame > 0 && static_cast<int>(weak_in->size()) > max_per_frame))
    return;
  const std::vector<Detection>& weak = *weak_in;
  std::vector<CostPair> pairs;  // track, weak candidate, distance (px) from the prediction
  for (size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    if (w->slots[i].meas >= 0 ||
        (t.state != TrackState::kConfirmed && t.state != TrackState::kCoasting))
      continue;
    const Eigen::Vector2d c = t.kf.Centre();
    for (size_t k = 0; k < weak.size(); ++k)
      if (InGate(t, weak[k])) {
        const cv::Point2d wc = CentreOf(weak[k]);
        pairs.push_back({std::hypot(wc.x - c(0), wc.y - c(1)), i, k});
      }
  }
  const std::vector<int> taken = GreedyAssignment(std::move(pairs), tracks_.size(), weak.size());
  for (size_t i = 0; i < taken.size(); ++i) {
    if (taken[i] < 0) continue;
    w->slots[i].meas = static_cast<int>(w->meas.size());
    Measurement m;
    m.det = weak[static_cast<size_t>(taken[i])];
    m.weak = true;
    m.tbd = tbd;
    if (statistics && static_cast<size_t>(taken[i]) < statistics->size())
      m.tbd_statistic = (*statistics)[static_cast<size_t>(taken[i])];
    m.taken = true;
    w->meas.push_back(std::move(m));
  }
}

bool Tracker::MergedIntoLarger(size_t i, const FrameWork& w) const {
  const TrackParams& tp = params_.track;
  if (!(tp.group_margin_rel > 0)) return false;
  const cv::Rect2d& own = w.slots[i].pred_px;
  for (size_t j = 0; j < w.slots.size(); ++j) {
    const Slot& s = w.slots[j];
    if (j != i && s.claims && s.meas >= 0 && s.pred_px.area() > own.area() && own.area() > 0) {
      const cv::Rect2d region = GrowBox(s.pred_px, tp.group_margin_rel);
      if ((own & region).area() >= own.area() - 1e-9) return true;
    }
  }
  return false;
}

void Tracker::Miss(size_t i, const cv::Rect2d& prev_box, const TrackerInput& in, FrameWork* w) {
  const TrackParams& tp = params_.track;
  Track& t = tracks_[i];
  ++t.misses;
  t.consecutive_hits = 0;
  const bool tentative = t.state == TrackState::kTentative;
  const bool timed_out = !(tp.lifecycle && t.misses <= (tentative ? tp.max_tentative_coast_frames
                                                                  : tp.max_coast_frames));
  const bool keep = !timed_out && !MergedIntoLarger(i, *w);
  t.state =
      !keep ? TrackState::kDeleted : (tentative ? TrackState::kTentative : TrackState::kCoasting);
  Finish(t, true, prev_box, nullptr, in, w);
  if (keep) {
    w->next.push_back(t);
  } else if (timed_out && tp.rebirth_frames > 0) {
    t.was_confirmed = !tentative;
    t.deleted_frame = in.frame_index;
    t.warning = false;
    dead_.push_back(t);
  }
}

Tracker::HitEvidence Tracker::MeasureHit(const Track& t, const Detection& d) const {
  const TrackParams& tp = params_.track;
  HitEvidence e;
  const double area = AreaOf(d);
  e.delta_d_px = cv::norm(CentreOf(d) - t.ref_centre_px);
  // Frames since the track's previous detection; gap-aware scoring takes the terms per frame.
  const int gap = params_.hypothesis.gap_per_frame ? t.misses + 1 : 1;
  e.delta_d_step_px = e.delta_d_px / gap;
  e.rel_area = t.last_area_px > 0 ? (area - t.last_area_px) / t.last_area_px : 0.0;
  e.growing = area >= tp.min_area_growth * t.last_area_px;
  if (gap > 1) {
    e.rel_area = t.last_area_px > 0 ? std::pow(area / t.last_area_px, 1.0 / gap) - 1.0 : 0.0;
    e.growing = area >= std::pow(tp.min_area_growth, gap) * t.last_area_px;
  }
  return e;
}

bool Tracker::NearestTo(const Track& t, size_t k, double delta_d_px, const FrameWork& w) const {
  for (size_t j = 0; j < w.strong_count; ++j)
    if (j != k && cv::norm(CentreOf(w.meas[j].det) - t.ref_centre_px) < delta_d_px) return false;
  return true;
}

void Tracker::Score(Track& t, const HitEvidence& e, bool nearest) const {
  const HypothesisParams& hp = params_.hypothesis;
  const double p_area = NormalizeAreaChange(e.rel_area, hp);
  const double p_dist = NormalizeDistance(e.delta_d_step_px, hp);
  const double p_con = ConnectionProbability(p_area, p_dist, hp);
  const bool consecutive = t.misses == 0 || hp.gap_per_frame;
  const double p_obj = (e.growing && nearest && consecutive) ? 1.0 : hp.p_obj_violation;
  t.log_likelihood = UpdateLogLikelihood(t.log_likelihood, {HypothesisTerm{p_con, p_obj}}, hp);
}

void Tracker::UpdateKalman(Track& t, const Detection& d) const {
  const BoxMeas z = MeasFromRect(d.bbox_px);
  if (!t.velocity_init && t.misses == 0) {
    // Eq. 10 uses the previous detection in the current frame's pixels when compensated.
    BoxMeas zp = t.last_meas;
    zp(0) = t.ref_centre_px.x;
    zp(1) = t.ref_centre_px.y;
    t.kf.InitVelocity(zp, z, params_.kalman);
  } else {
    // After a gap eq. 10 (a one-frame difference) does not apply: the filter, started with
    // zero velocity, learns it from the updates.
    t.kf.Update(z, params_.kalman);
  }
  t.velocity_init = true;
  t.last_meas = z;
}

void Tracker::Hit(Track& t, const cv::Rect2d& prev_box, size_t k, const TrackerInput& in,
                  FrameWork* w) {
  const TrackParams& tp = params_.track;
  Measurement& m = w->meas[k];
  const HitEvidence e = MeasureHit(t, m.det);
  if (tp.reset_on_no_growth && !e.growing && !m.weak) {
    // Paper, Fig. 3: assumption 3 broken -> this track is reset; the detection starts anew.
    t.state = TrackState::kDeleted;
    Finish(t, true, prev_box, nullptr, in, w);
    m.taken = false;
    return;
  }
  // A weak candidate is a hit that updates the Kalman box, but its size, cut down by the
  // erosion that erased it, is no evidence of approach: eq. 8 skips it.
  if (!m.weak) Score(t, e, NearestTo(t, k, e.delta_d_px, *w));
  UpdateKalman(t, m.det);
  t.last_box_px = m.det.bbox_px;
  t.ref_centre_px = CentreOf(m.det);
  if (!m.weak) t.last_area_px = AreaOf(m.det);
  ++t.detections;
  ++t.consecutive_hits;
  t.misses = 0;
  const int need = tp.lifecycle ? tp.confirm_hits : 2;
  // Without tentative coasting every detection of a tentative track is consecutive.
  if (t.state == TrackState::kCoasting || t.detections >= need || t.state == TrackState::kConfirmed)
    t.state = TrackState::kConfirmed;
  if (tp.ghost_radius_rel > 0) t.recent_boxes_px.emplace_back(in.frame_index, m.det.bbox_px);
  Finish(t, true, prev_box, &m, in, w);
  w->next.push_back(t);
}

void Tracker::Birth(const TrackerInput& in, FrameWork* w) {
  for (size_t k = 0; k < w->strong_count; ++k) {
    if (w->meas[k].taken) continue;
    Track t = NewTrack(w->meas[k].det, in.frame_index);
    Finish(t, false, cv::Rect2d(), &w->meas[k], in, w);
    w->next.push_back(std::move(t));
  }
}

Tracker::WarningVerdict Tracker::DecideWarning(const Track& t) const {
  WarningVerdict v;
  const double probability = ApproachProbability(t.log_likelihood, params_.hypothesis);
  v.tests = EvaluateWarningTests(t, probability);
  if (params_.warning.decision == WarningDecision::kCollision) {
    if (t.collision_ready) {
      v.collision = t.collision.Estimate();
      v.tests.collision = CollisionWarns(v.collision, probability, params_.collision, &v.p_warn);
    }
    v.warns = v.tests.shown && v.tests.collision;
  } else {
    v.warns = v.tests.shown && v.tests.probability;
  }
  return v;
}

void Tracker::Finish(Track& t, bool had_prev, const cv::Rect2d& prev_box, const Measurement* m,
                     const TrackerInput& in, FrameWork* w) const {
  if (params_.warning.decision == WarningDecision::kCollision) StepCollision(t, m, in);
  const WarningVerdict v = DecideWarning(t);
  if (m && t.state == TrackState::kConfirmed) {
    t.warning = v.warns;
    if (t.warning && t.first_warning_frame < 0) {
      t.first_warning_frame = in.frame_index;
      w->out.new_warning_ids.push_back(t.id);
    }
  } else if (t.state == TrackState::kDeleted || t.state == TrackState::kTentative) {
    t.warning = false;
  }
  w->out.tracks.push_back(Report(t, v, had_prev, prev_box, m));
}

}  // namespace aw
