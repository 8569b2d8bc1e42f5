// Scene lookups. The loader has already checked every cross reference, so a failed lookup here
// means a caller asked for a name the scene does not define.
#include "core/scene/scene.h"

#include "core/error.h"

namespace iw {

const MaterialSpec& Scene::material(const std::string& name) const {
  for (const MaterialSpec& m : materials)
    if (m.name == name) return m;
  std::string known;
  for (const MaterialSpec& m : materials) known += (known.empty() ? "" : ", ") + m.name;
  throw InputError("no material named \"" + name +
                   "\" (materials: " + (known.empty() ? "none defined" : known) + ")");
}

}  // namespace iw
