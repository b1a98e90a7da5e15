#pragma once
//! resample: the Catmull-Clark multiresolution surface over M_H0 (report section 3.4,
//! "Resampling and multiresolution analysis"). Each region of P_S is parameterized over its
//! coarse polygon (nodes/multires/parameterize.h); the M_H0 quads of each coarse face are laid out in
//! that polygon (corners on the polygon's corners, coarse-edge points on its side midpoints,
//! interior points by a Tutte embedding); every finest-level vertex (L-1 uniform refinements
//! of M_H0, OpenSubdiv) gets its chart position by bilinear subdivision of that layout and is
//! placed on the input surface there. Multiresolution analysis (nodes/multires/analysis.h)
//! then derives the coarser levels and the detail vectors.
//! \pre `quads.face_coarse` names, for each M_H0 quad, the coarse face it lies in; the
//! M_H0 quads of a coarse face form a disk whose boundary has two M_H0 edges per side.
//! \throw InvalidInput naming the coarse face / region that breaks a precondition.
#include <vector>

#include "framework/param_binding.h"
#include "nodes/geometry/domain.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/geometry/multires.h"
#include "nodes/multires/analysis.h"
#include "nodes/multires/parameterize.h"
#include "nodes/geometry/types.h"

namespace patina {

//! Defaults of `ResampleParams`; names, bounds, enum names and docs are its ParamBinding
//! (resample_params() below).
struct ResampleParams {
  int levels = 4;                                       // L, number of levels M_H0 .. M_H(L-1)
  AnalysisMethod analysis = AnalysisMethod::LeastSquares;  // how coarser levels are derived
  ParamWeights weights = ParamWeights::MeanValue;       // interior parameterization weights
  ChartPolygon polygon = ChartPolygon::Angles;          // chart polygons
  int stretch = 3;  // stretch-minimizing reweighting rounds of each chart (ParameterizeParams)
  int untangle = 20;  // sweeps untangling folded finest quads (docs/resample.md)
  double untangle_reach = 0.5;  // bound of an untangled vertex's move, x its shortest incident edge (0 = none)
  int midpoints = 8;  // samples along each chart-interior edge placing its child at half its surface arc length (0 = chart midpoints)
  int relax = 0;   // Gauss-Seidel sweeps relaxing the finest vertices in their charts
  int balance = 0;  // Gauss-Seidel sweeps evening out the M_H0 quads' surface areas in their charts
  bool diagonals = true;  // split each bent finest quad along the diagonal nearer the input (false: the shorter one)
  bool snap_chains = true;  // with snap_creases: bent input vertices inside coarse edge chains get a finest vertex
  double snap_creases = 10;  // input edges bent by at least this many degrees pull a finest vertex onto each crossing (0 = off)
  int threads = 0;                                      // 0 = all cores; does not change results
};

struct ResampleResult {
  MultiresSurface surface;
  TriMesh finest;  //!< the finest level as triangles (MultiresSurface::finest_split)
};

//! The parameters of `resample`: names, bounds, enum names, docs (the one declaration besides
//! the struct's defaults), read from a ParamSet and checked for structs handed in directly.
const ParamBinding<ResampleParams>& resample_params();

ResampleResult resample(const TriMesh& mesh, const Partition& partition, const PolyMesh& coarse,
                        const QuadMesh& quads, const ResampleParams& p = {});

//! Chart positions of the M_H0 face corners: uv[f][j] is corner j of quad f in the k-gon of
//! coarse face quads.face_coarse[f] (see the header comment). Exposed for tests.
std::vector<std::array<Vec2, 4>> layout_quads_in_charts(const PolyMesh& coarse, const QuadMesh& quads,
                                                        ChartPolygon polygon = ChartPolygon::Angles);

//! The diagonal each finest quad is split along (0 = q0-q2, 1 = q1-q3): split_quads' choice,
//! unless the quad is bent by more than `tol` and the other diagonal lies nearer the input
//! (exact distances through `cpi`; `near`, per vertex an input triangle or -1, only speeds the
//! queries up). See docs/resample.md, "Finest triangles". Exposed for tests.
std::vector<std::uint8_t> choose_diagonals(const std::vector<std::array<int, 4>>& faces, const std::vector<Vec3>& pos,
                                           const std::vector<int>& near, const ClosestPointIndex& cpi, double tol);

//! A level of the surface as a triangle mesh (level_triangles: the finest level split along
//! finest_split, the others along their shorter diagonals), with the level's colors when the
//! surface has them.
TriMesh level_trimesh(const MultiresSurface& s, int level);
//! the same into `out` (replacing its mesh, colors and UVs): an OpenMesh mesh cannot be moved,
//! so assigning a returned TriMesh copies it
void level_trimesh(const MultiresSurface& s, int level, TriMesh& out);

}  // namespace patina
