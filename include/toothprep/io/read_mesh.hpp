#pragma once
/// \file
/// Reading and writing a mesh file chosen by its extension (.stl, .ply, .obj; case-insensitive).

#include <filesystem>
#include <string>

#include "toothprep/io/obj.hpp"
#include "toothprep/io/ply.hpp"
#include "toothprep/io/stl.hpp"
#include "toothprep/mesh/weld.hpp"

namespace toothprep {

/// Options of `read_mesh`.
struct ReadOptions {
  /// Weld an STL's triangle soup into an indexed mesh (PLY and OBJ are indexed already).
  bool weld_stl = true;
  /// Weld tolerance (mm); negative: 1e-6 × the bounding-box diagonal.
  double weld_tolerance_mm = -1;
  /// Drop the faces welding collapses (repeated vertex index).
  bool drop_degenerate_faces = false;
};

/// Options of `write_mesh`; the PLY-only fields are ignored for STL and OBJ.
struct WriteOptions {
  bool binary = true;       ///< STL and PLY: binary (default) or ASCII
  bool big_endian = false;  ///< PLY binary byte order
  const VertexColours* vertex_colours = nullptr;  ///< PLY only: #V×3 RGB
};

/// The mesh file formats.
enum class MeshFormat { stl, ply, obj };

/// The format of a path from its extension; throws IoError naming the path for any other extension.
inline MeshFormat mesh_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  if (ext == ".stl") return MeshFormat::stl;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".obj") return MeshFormat::obj;
  throw IoError(path.string() + ": unknown mesh file extension " + io_detail::quote(path.extension().string()) +
                " (expected .stl, .ply or .obj)");
}

/// Reads a mesh (mm) by extension; STL is welded unless `weld_stl` is false. Throws IoError naming
/// the file, the byte offset or line, and the problem.
inline TriMesh<double> read_mesh(const std::filesystem::path& path, const ReadOptions& opt = {}) {
  switch (mesh_format(path)) {
    case MeshFormat::stl: {
      TriMesh<double> soup = read_stl(path);
      if (!opt.weld_stl) return soup;
      return weld(soup, WeldOptions<double>{.tolerance_mm = opt.weld_tolerance_mm, .drop_degenerate_faces = opt.drop_degenerate_faces});
    }
    case MeshFormat::ply: return read_ply(path);
    case MeshFormat::obj: return read_obj(path);
  }
  return {};
}

/// Writes any TriangleMesh (mm) by extension, replacing the file. Throws IoError for an unknown
/// extension or a failed write, InputError for out-of-range face indices.
template <TriangleMesh M>
void write_mesh(const std::filesystem::path& path, const M& mesh, const WriteOptions& opt = {}) {
  switch (mesh_format(path)) {
    case MeshFormat::stl: write_stl(path, mesh, opt.binary); return;
    case MeshFormat::ply:
      write_ply(path, mesh, PlyWriteOptions{.binary = opt.binary, .big_endian = opt.big_endian, .vertex_colours = opt.vertex_colours});
      return;
    case MeshFormat::obj: write_obj(path, mesh); return;
  }
}

}  // namespace toothprep
