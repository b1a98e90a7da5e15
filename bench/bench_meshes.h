#pragma once
// Meshes for the benchmarks: a mesh of data/ through Patina's reader, optionally refined by
// Loop subdivision steps (OpenMesh LoopT, 4x the faces per step: bunny_closed.obj with 2 steps
// has 954,624 faces, the "about one million faces" of issues 3 and 5), and the allocator tuning.
#include <string>

#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "framework/allocator.h"
#include "nodes/geometry/types.h"

namespace patina::bench {

// the allocator tuning of the patina binary (framework/allocator.h), so benchmarks time what a
// run does
inline const bool kAllocatorTuned = (tune_allocator(), true);

inline TriMesh data_mesh(const std::string& file_in_data, int loop_steps = 0) {
  TriMesh t = read_mesh(std::string(PATINA_SOURCE_DIR) + "/data/" + file_in_data);
  if (loop_steps > 0) {
    OpenMesh::Subdivider::Uniform::LoopT<OMesh> loop;
    loop.attach(t.mesh);
    loop(loop_steps);
    loop.detach();
    t.mesh.update_face_normals();
  }
  return t;
}

}  // namespace patina::bench
