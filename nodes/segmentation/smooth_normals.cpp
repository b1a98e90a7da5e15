#include "nodes/segmentation/smooth_normals.h"

#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/register.h"

namespace patina {

namespace {

FaceField smooth(const TriMesh& mesh, int iterations, Context* ctx) {
  const auto& m = mesh.mesh;
  const std::size_t nf = m.n_faces();
  // neighbours in a fixed order (the face's halfedges), so each sum is computed the same way
  // whatever thread does it
  std::vector<std::array<int, 3>> nb(nf, {-1, -1, -1});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
    for (std::size_t f = r.begin(); f < r.end(); ++f) {
      int k = 0;
      for (auto h : m.fh_range(OMesh::FaceHandle(int(f)))) {
        auto g = m.opposite_face_handle(h);
        if (k < 3) nb[f][k++] = g.is_valid() ? g.idx() : -1;
      }
    }
  });
  FaceField out;
  out.values.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) out.values[f] = m.normal(OMesh::FaceHandle(int(f)));
  std::vector<Vec3> next(nf);
  for (int it = 0; it < iterations; ++it) {
    if (ctx && ctx->cancelled()) throw Error("smooth-normals: cancelled");
    const auto& cur = out.values;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 2048), [&](const auto& r) {
      for (std::size_t f = r.begin(); f < r.end(); ++f) {
        Vec3 s = cur[f];
        for (int g : nb[f])
          if (g >= 0) s += cur[g];
        double len = s.norm();
        next[f] = len > 0 ? Vec3(s / len) : cur[f];
      }
    });
    out.values.swap(next);
    if (ctx) ctx->progress(double(it + 1) / iterations);
  }
  return out;
}

FaceField run_smooth(const TriMesh& mesh, const SmoothNormalsParams& p, Context* ctx) {
  smooth_normals_params().check(p);
  if (mesh.num_faces() == 0) throw InvalidInput("smooth-normals: mesh '" + mesh.source_name + "' has no faces");
  if (p.threads > 0) {
    tbb::task_arena arena(p.threads);
    return arena.execute([&] { return smooth(mesh, p.iterations, ctx); });
  }
  return smooth(mesh, p.iterations, ctx);
}

}  // namespace

FaceField smooth_normals(const TriMesh& mesh, const SmoothNormalsParams& p) { return run_smooth(mesh, p, nullptr); }

const ParamBinding<SmoothNormalsParams>& smooth_normals_params() {
  using P = SmoothNormalsParams;
  static const auto b = ParamBinding<P>("smooth-normals")
      .integer("iterations", &P::iterations, 0, 1000, "smoothing passes; 0 = face normals")
      .integer("threads", &P::threads, 0, 1024, "worker threads, 0 = all cores").no_effect();
  return b;
}

NodeSpec make_smooth_normals_spec() {
  NodeSpec s;
  s.type = "smooth-normals";
  s.version = 1;
  s.doc = "Laplacian smoothing of the face-normal field over edge-adjacent faces";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}};
  s.outputs = {{"normals", "FaceField", "#F smoothed unit normals"}};
  s.params = smooth_normals_params().specs();
  s.bound_params = smooth_normals_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = smooth_normals_params().read(ps);
    return {{"normals", std::make_shared<FaceField>(run_smooth(in.get<TriMesh>("mesh"), p, &ctx))}};
  };
  return s;
}

void register_smooth_normals(Registry& registry) { registry.add_node(make_smooth_normals_spec()); }

}  // namespace patina
