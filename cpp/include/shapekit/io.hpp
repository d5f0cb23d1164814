#pragma once
// Mesh file I/O: OBJ, OFF, STL (ascii and binary) and PLY (ascii, binary little and big endian).
//
// The readers are shapekit's own: they read the whole file into memory, parse with
// std::from_chars and bounds-check every count and index, so that any input either parses into
// a valid MeshData (every face index < n_vertices, every face with >= 3 corners, every position
// finite) or throws FormatError naming the file, the 1-based line (text) and the byte offset.
// Nothing is silently dropped: what a reader skips (OBJ groups, PLY properties it does not
// know, OFF face colours, ...) is reported once per kind in MeshData::warnings.
//
// Vertices keep the file's own numbering. OBJ texture coordinates and normals never split
// vertices: they are separate tables indexed per face corner. STL is read as the unwelded
// triangle soup it stores (3 vertices per facet, facet i = face i) unless `weld` is set.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

struct MeshData {
  std::vector<double> points;               // n x 3
  Csr faces;                                // polygons, corners in winding order
  std::vector<double> vertex_normals;       // n x 3, or empty
  std::vector<std::uint8_t> vertex_colors;  // n x color_channels, or empty
  int color_channels = 0;                   // 3 (RGB) or 4 (RGBA); 0 without colours
  std::vector<double> texcoords;            // OBJ vt table: n_texcoords x texcoord_dims
  int texcoord_dims = 0;                    // 2 or 3; 0 without texture coordinates
  std::vector<Index> corner_texcoords;      // one per face corner, -1 where absent; empty if none
  std::vector<double> normals;              // OBJ vn table: n_normals x 3
  std::vector<Index> corner_normals;        // one per face corner, -1 where absent; empty if none
  std::vector<std::string> tags;            // OpenSubdiv 't ...' lines (comment removed, tokens
                                            // joined by single spaces)
  std::vector<std::string> warnings;        // what was skipped, e.g. "ignored 3 group (g) lines"

  std::size_t n_vertices() const { return points.size() / 3; }
  std::size_t n_faces() const { return faces.n_rows(); }
  std::size_t n_corners() const { return faces.indices.size(); }
};

// Reads a mesh file. `format` is "obj", "off", "stl" or "ply" (case-insensitive); empty means
// "from the file name's extension". `weld` merges vertices with bit-identical positions
// (-0.0 and 0.0 count as equal) in order of first appearance, keeping the first vertex's normal
// and colour; it is meant for STL soups but applies to every format.
// Throws FormatError for every problem with the file (including a missing or empty file).
MeshData read_mesh(const std::string& path, const std::string& format = "", bool weld = false);

// The same on bytes already in memory; `name` stands for the path in error messages.
MeshData parse_mesh(const char* data, std::size_t size, const std::string& format, const std::string& name = "<memory>",
                    bool weld = false);

// Writes a mesh. `format` as for read_mesh; `binary` selects binary STL and binary little-endian
// PLY (OBJ and OFF are always text). Text formats print doubles in the shortest form that reads
// back to the same double, so text round trips are exact too. What each format holds:
//   OBJ  v (+ r g b as floats in [0, 1]), vt, vn, f v/vt/vn, t tags. Per-vertex normals without
//        a vn table are written as one vn per vertex. Alpha is not representable.
//   OFF  [C][N]OFF with per-vertex normals and RGB(A) colours.
//   STL  triangles only (InvalidInput names the first other face), facet normal computed;
//        binary STL stores float32 positions.
//   PLY  vertex x y z [nx ny nz] [red green blue [alpha]] as float when every value is exactly a
//        float, else double; face list uchar (or int) int vertex_indices.
// Throws InvalidInput for inconsistent MeshData and FormatError if the file cannot be written.
void write_mesh(const std::string& path, const MeshData& mesh, const std::string& format = "", bool binary = true);

// The bytes write_mesh would write (format must be given).
std::string format_mesh(const MeshData& mesh, const std::string& format, bool binary = true);

// Merges vertices with bit-identical positions (see read_mesh). Returns how many were removed.
std::size_t weld_vertices(MeshData& mesh);

// Checks array sizes, face offsets and every index of a MeshData; throws InvalidInput.
void validate_mesh_data(const MeshData& mesh);

// "obj", "off", "stl" or "ply" from a path's extension (lower-cased), or "" if unknown.
std::string mesh_format_from_path(const std::string& path);

}  // namespace shapekit
