#pragma once
//! Structural checks of a mesh file's bytes, run before OpenMesh's reader sees them.
//!
//! OpenMesh's readers trust their input: a PLY header without `end_header` makes its header
//! loop spin forever, an OFF face count runs its face loop past the end of the file, a count
//! in a header is allocated and looped over whatever the file holds, and a token it cannot
//! read leaves its stream stuck while it keeps adding elements. So the header is parsed here,
//! every declared count is checked against what the file can hold (binary: exact bytes per
//! element from the declared property types; ASCII: every token of every element is present
//! and readable as what the reader will read it as), and layouts the reader would silently
//! misread are refused. The checks cost one pass over bytes already in memory.
//! See docs/io.md, "Malformed files".
#include <string>
#include <string_view>

namespace patina {

//! Checks a .ply, .off, .stl or .obj file's structure (`ext` lower-case with the dot; other
//! extensions are accepted unchecked). `name` is the file name used in messages.
//! \throw InvalidInput "<name>: <where>: <what>, got <bad value>; <likely fix>"
void check_mesh_file_structure(std::string_view bytes, const std::string& ext, const std::string& name);

}  // namespace patina
