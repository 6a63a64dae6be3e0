// The payloads of the tactile stages (capture.tactile, classify.fabric; docs/tactile.md).
#pragma once

#include <string>
#include <vector>

#include "engine/packet.h"
#include "tactile/window.h"

namespace graspflow::tactile {

/// classify.fabric's verdict on one window.
struct FabricClass {
  std::string sensor;
  bool classified = false;
  std::string why;            ///< when not classified
  int winner = -1;            ///< class index; -1 when not classified
  std::string material;       ///< the winner's name
  int material_id = -1;       ///< the winner's data-set id
  int true_material_id = -1;  ///< the window's truth when known
  bool tie = false;
  std::vector<std::string> class_names;
  std::vector<int> class_ids;
  std::vector<int> votes;
  std::vector<double> margins;
};

}  // namespace graspflow::tactile

GRASPFLOW_PORT_TYPE(graspflow::tactile::TactileWindow, "tactile")
GRASPFLOW_PORT_TYPE(graspflow::tactile::FabricClass, "fabric")
