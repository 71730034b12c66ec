// CAD models as parts: any file assimp reads (STL, OBJ, PLY, ...) via io::import_cad.
#include "binfuse/core/error.h"
#include "binfuse/io/cad_import.h"
#include "binfuse/sim/parts.h"

namespace binfuse::sim {

PartModel load_part_model(const std::filesystem::path& file, const Material& material) {
  require(std::filesystem::is_regular_file(file), "model file not found", file.string(),
          "pass an existing STL, OBJ or PLY file in mm");
  Mesh mesh = io::import_cad(file);
  return part_from_mesh(file.stem().string(), std::move(mesh), material);
}

}  // namespace binfuse::sim
