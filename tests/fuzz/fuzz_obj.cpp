// libFuzzer target for the OBJ reader: any bytes must give a mesh or an error, never a
// crash or a sanitizer report; every face index of a mesh that was read is in range.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "heatpose/io/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  const auto mesh = heatpose::read_obj_from_buffer<double>(text, size, "fuzz.obj", heatpose::MeshReadOptions::all());
  if (!mesh) {
    if (mesh.error().message.rfind("fuzz.obj: ", 0) != 0) std::abort();
    return 0;
  }
  if (mesh->faces.size() > 0 && (mesh->faces.minCoeff() < 0 || mesh->faces.maxCoeff() >= mesh->num_vertices()))
    std::abort();
  if (mesh->has_normals() && mesh->normals.cols() != mesh->num_vertices()) std::abort();
  if (mesh->has_uvs() && mesh->uvs.cols() != mesh->num_vertices()) std::abort();
  if (!mesh->vertices.allFinite()) std::abort();
  return 0;
}
