#include "ui/param_history.hpp"

namespace aw::ui {

void ParamHistory::Record(const Params& before, const std::string& key, bool continues) {
  redo_.clear();
  if (continues && !key.empty() && key == last_key_ && !undo_.empty()) return;
  undo_.push_back(before);
  if (undo_.size() > kMaxUndo) undo_.pop_front();
  last_key_ = key;
}

bool ParamHistory::Undo(const Params& current, Params* out) {
  if (undo_.empty()) return false;
  *out = undo_.back();
  undo_.pop_back();
  redo_.push_back(current);
  last_key_.clear();
  return true;
}

bool ParamHistory::Redo(const Params& current, Params* out) {
  if (redo_.empty()) return false;
  *out = redo_.back();
  redo_.pop_back();
  undo_.push_back(current);
  if (undo_.size() > kMaxUndo) undo_.pop_front();
  last_key_.clear();
  return true;
}

}  // namespace aw::ui
