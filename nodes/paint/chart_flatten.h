#pragma once
//! Flattening the charts of a texture atlas (report sections 2.3 and 3.3): each region of a
//! partition (normally P_N) is projected orthographically along its height direction h.
//! (R1) makes that projection injective; it is checked here (every projected triangle
//! positive and non-degenerate, boundary edges pairwise disjoint), and a region whose
//! projection folds is split rather than emitting an overlap: faces with n.h < min_cos go to
//! their own charts, and a chart whose boundary self-intersects is cut in two (recursively).
//! Optionally each chart is relaxed by LSCM (Levy et al. 2002, Eigen sparse Cholesky) and the
//! relaxed layout is kept only when it is injective too; relaxed charts are scaled to keep
//! their surface area, so one texels-per-unit scale holds for all charts.
//! \pre a triangle mesh; labels #F in [0, num_regions).  \throw InvalidInput otherwise.
#include <array>
#include <string>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

//! Plain arrays of a TriMesh, the form the atlas kernels work on.
struct MeshArrays {
  std::vector<Vec3> points;               //!< #V
  std::vector<std::array<int, 3>> faces;  //!< #F, vertex ids in stored order
  std::vector<Vec3> normals;              //!< #F unit (zero for degenerate faces)
  std::vector<double> areas;              //!< #F
  std::vector<std::array<int, 3>> adjacent;  //!< #F: face across edge (v_k, v_k+1), -1 = none
  static MeshArrays from(const TriMesh& mesh);
  static MeshArrays from(std::vector<Vec3> points, std::vector<std::array<int, 3>> faces);
};

enum class ChartRelax { None, Lscm };

struct ChartFlattenParams {
  double min_cos = 0.25;  //!< (R1) fold threshold: faces with n.h below it split off, (0, 1)
  ChartRelax relax = ChartRelax::Lscm;  //!< relaxation after projection (kept only if injective)
  int threads = 0;        //!< 0 = all cores; does not change results
};

//! One flattened chart, in model units (before packing).
struct FlatChart {
  int region = -1;                       //!< partition region it comes from
  Vec3 normal{0, 0, 1};                  //!< height direction h it was projected along
  std::vector<int> faces;                //!< mesh faces, ascending
  std::vector<std::array<Vec2, 3>> uv;   //!< per face of `faces`, per corner, model units
  double area_3d = 0;                    //!< surface area of its faces
  bool relaxed = false;                  //!< LSCM layout kept
};

std::vector<FlatChart> flatten_charts(const MeshArrays& mesh, const std::vector<int>& labels,
                                      const ChartFlattenParams& p = {});

//! Height direction h of a chart: the normalized area-weighted sum of its face normals, summed
//! in the order of `faces` (or the largest face's normal when that sum nearly vanishes).
Vec3 chart_height_direction(const MeshArrays& mesh, const std::vector<int>& faces);

//! The chart flatten_charts makes of a region with exactly these faces when it keeps the
//! region whole: projected along the area-weighted mean normal h and relaxed as `p.relax`
//! says. False (with `why`) when flatten_charts would split the region: a degenerate face, a
//! face with n.h < p.min_cos, faces not edge-connected, or a projection that is not
//! injective. `faces` sorted ascending. `chart.region` is -1.
bool flatten_whole_chart(const MeshArrays& mesh, const std::vector<int>& faces, const ChartFlattenParams& p,
                         FlatChart& chart, std::string* why = nullptr);

//! Splits an edge-connected face set (sorted) in two edge-connected halves, grown at once by
//! breadth-first search from two far-apart faces (how flatten_charts cuts a chart whose
//! projection folds). Each half sorted; one is empty when all faces share one centroid.
std::array<std::vector<int>, 2> bisect_faces(const MeshArrays& mesh, const std::vector<int>& faces);

//! Injectivity of a chart layout: every triangle positively oriented with area above
//! `min_area`, no two boundary edges crossing. `why` (optional) tells what failed.
bool chart_is_injective(const MeshArrays& mesh, const FlatChart& chart, double min_area,
                        std::string* why = nullptr);

//! A stand-in for P_N and the naive baseline: each face labeled with the nearest of the 26
//! cube directions (vertices, edge midpoints, face centers) of its normal (`normals` #F, or
//! the raw face normals when empty), then split into edge-connected components that do not
//! cross `cut_edges` (vertex pairs; e.g. constraint edges as clip boundaries).
Partition direction_partition(const MeshArrays& mesh, const std::vector<Vec3>& normals = {},
                              const std::vector<std::array<int, 2>>& cut_edges = {});

}  // namespace patina
