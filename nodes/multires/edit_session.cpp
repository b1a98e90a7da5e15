#include "nodes/multires/edit_session.h"

#include <string>

#include "framework/errors.h"

namespace patina {

EditSession::EditSession(MultiresSurface base) : syn_(base), current_(std::move(base)) {}

const VariationalRegion& EditSession::region() const {
  if (!region_) throw InvalidInput("edit session: no handles picked yet (pick control points first)");
  return *region_;
}

const std::vector<int>& EditSession::support(int level) const {
  region();
  if (level < 0 || level >= int(support_.size()))
    throw InvalidInput("edit session: level must be in [0, " + std::to_string(support_.size() - 1) + "], got " +
                       std::to_string(level));
  return support_[level];
}

void EditSession::select(int level, std::vector<int> handles, const RoiSpec& roi) {
  release();
  const int nl = int(current_.levels.size());
  if (level < 0 || level >= nl)
    throw InvalidInput("edit session: level must be in [0, " + std::to_string(nl - 1) + "], got " + std::to_string(level));
  auto region = std::make_unique<VariationalRegion>(current_.levels[level], level, std::move(handles), roi);
  support_ = syn_.support(level, region->roi());
  region_ = std::move(region);
  level_ = level;
  roi_ = roi;
}

EditParams EditSession::params_of(const EditTransform& t) const {
  EditParams p;
  p.mode = EditMode::Variational;
  p.level = level_;
  p.vertices = region_->handles();
  p.roi_rings = roi_.rings;
  p.roi = roi_.vertices;
  p.fixed = roi_.fixed;
  p.displacement = t.translate;
  p.normal_offset = t.normal_offset;
  p.rotate_axis = t.rotate_axis;
  p.rotate_deg = t.rotate_deg;
  p.scale = t.scale;
  return p;
}

void EditSession::update(const MultiresSurface& start, const EditTransform& t) {
  apply_variational(syn_, *region_, support_, start, level_, t, current_);
  changed_ = support_.back();
}

const std::vector<int>& EditSession::drag(const EditTransform& t) {
  region();  // throws without a selection
  if (!dragging_) {
    start_ = std::make_unique<MultiresSurface>(current_);
    dragging_ = true;
    undone_.clear();
  }
  transform_ = t;
  update(*start_, t);
  return changed_;
}

void EditSession::release() {
  if (!dragging_) return;
  done_.push_back({params_of(transform_), std::move(*start_)});
  start_.reset();
  dragging_ = false;
}

bool EditSession::undo() {
  release();
  if (done_.empty()) return false;
  Step s = std::move(done_.back());
  done_.pop_back();
  std::swap(current_, s.before);  // a step in undone_ holds its result, to swap back on redo
  undone_.push_back(std::move(s));
  changed_.clear();
  return true;
}

bool EditSession::redo() {
  release();
  if (undone_.empty()) return false;
  Step s = std::move(undone_.back());
  undone_.pop_back();
  std::swap(current_, s.before);
  done_.push_back(std::move(s));
  changed_.clear();
  return true;
}

std::vector<EditParams> EditSession::step_params() const {
  std::vector<EditParams> out;
  for (const auto& s : done_) out.push_back(s.params);
  return out;
}

}  // namespace patina
