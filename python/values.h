#pragma once
// Patina values as Python objects (docs/python.md): a `patina.Value` holds the shared,
// immutable C++ value; its fields are NumPy arrays that view the C++ storage (read-only, the
// Value as their base, so the storage lives as long as any view) or, for data OpenMesh keeps
// only as half-edges (faces), fresh copies. Values built from arrays go through the readers'
// checks (nodes/io/mesh_io.h) and carry their messages.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include "framework/registry.h"
#include "framework/value.h"

namespace patina::py {

namespace pb = pybind11;

//! What Python holds: one immutable value of any registered type.
struct PyValue {
  ValuePtr value;
};

pb::object wrap(ValuePtr v);
//! a Value argument's C++ value; \throw TypeError naming `what` otherwise
ValuePtr unwrap(const pb::handle& h, const std::string& what);
pb::object json_to_python(const nlohmann::json& j);
nlohmann::json python_to_json(const pb::handle& h);

//! Defines patina.Value and the constructors (mesh, image, face_field, partition, constraints).
void define_values(pb::module_& m, const Registry& registry);

}  // namespace patina::py
