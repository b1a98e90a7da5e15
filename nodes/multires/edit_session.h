#pragma once
//! An interactive variational edit of a multiresolution surface (report section 3.2, Figure 1):
//! the state behind `patina edit` (scripted or in the viewer). A selection (control level,
//! handles, ROI) factorises the ROI's thin-plate system once; each drag update is a
//! back-substitution and a re-synthesis of the ROI's Catmull-Clark support only, from the
//! surface at the drag's start. A released drag is one step, with undo / redo; each step is
//! exactly the `edit` node (mode: variational) with `step_params()`, so a graph that chains those
//! nodes reproduces the session's surface bit for bit.
//! Geometry only (no VTK): the viewer drives it and reads `surface()` and `last_changed()`.
#include <memory>
#include <vector>

#include "nodes/multires/edit.h"
#include "nodes/multires/edit_variational.h"

namespace patina {

class EditSession {
 public:
  explicit EditSession(MultiresSurface base);
  const MultiresSurface& surface() const { return current_; }
  const CatmarkHierarchy& hierarchy() const { return syn_.hierarchy(); }

  //! Chooses the control level, the handles and the ROI, and factorises (an open drag is
  //! released first). \throw InvalidInput (bad ids, a handle on a fixed point, ...)
  void select(int level, std::vector<int> handles, const RoiSpec& roi);
  bool has_selection() const { return bool(region_); }
  const VariationalRegion& region() const;
  int level() const { return level_; }

  //! Moves the handles by `t`, relative to the surface at the start of the drag (the first
  //! drag() after a select() or release() starts one). Returns the finest-level vertices that
  //! were recomputed (the ROI's support; everything else is untouched).
  const std::vector<int>& drag(const EditTransform& t);
  //! Ends the open drag as one step (nothing without one).
  void release();
  bool dragging() const { return dragging_; }

  //! Undoes the last step (an open drag is released first); false when there is none.
  bool undo();
  //! Re-applies the last undone step; false when there is none.
  bool redo();

  //! the committed steps, in order, as `edit` node parameters (mode: variational)
  std::vector<EditParams> step_params() const;
  //! the finest vertices the last drag() recomputed; empty after undo / redo (anything may differ)
  const std::vector<int>& last_changed() const { return changed_; }
  //! the points of `level` a drag of the current selection recomputes (empty above the control
  //! level); \throw InvalidInput without a selection
  const std::vector<int>& support(int level) const;

 private:
  struct Step {
    EditParams params;
    MultiresSurface before;  // in undone_: the step's result instead
  };
  EditParams params_of(const EditTransform& t) const;
  void update(const MultiresSurface& start, const EditTransform& t);

  SupportSynthesis syn_;
  MultiresSurface current_;
  std::unique_ptr<MultiresSurface> start_;  // the surface at the open drag's start
  std::unique_ptr<VariationalRegion> region_;
  int level_ = 0;
  RoiSpec roi_;
  std::vector<std::vector<int>> support_;
  bool dragging_ = false;
  EditTransform transform_;
  std::vector<Step> done_, undone_;
  std::vector<int> changed_;
};

}  // namespace patina
