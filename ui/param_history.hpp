// Undo/redo of parameter changes: a bounded history of whole parameter sets. The App records the
// set before each change; the scripted session keeps its own to check the lines after an undo.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "core/params/params.hpp"

namespace aw::ui {

class ParamHistory {
 public:
  // Sets kept for undo; the oldest is dropped beyond it.
  static constexpr size_t kMaxUndo = 100;

  // `before` is the set in force until a change. A change of `key` that continues the one
  // recorded last (one slider drag: `continues`) adds no new step, so one undo reverts the drag.
  // Any new change clears the redo list.
  void Record(const Params& before, const std::string& key = "", bool continues = false);
  // The set to return to, with `current` kept for redo; false when there is nothing to undo.
  bool Undo(const Params& current, Params* out);
  // The set undone last, with `current` kept for undo; false when there is nothing to redo.
  bool Redo(const Params& current, Params* out);

  size_t undo_depth() const { return undo_.size(); }
  size_t redo_depth() const { return redo_.size(); }

 private:
  std::deque<Params> undo_;
  std::vector<Params> redo_;
  std::string last_key_;  // key of the change recorded last ("" after undo/redo or a reset)
};

}  // namespace aw::ui
