#pragma once
// ParaView files (VTK XML PolyData, ASCII .vtp) of one state: discs as points with their
// radius (glyph them with a sphere or a 2D disc scaled by "radius"), displacement and
// velocity; contacts as lines between centres with their forces. SI units, box frame, z = 0.
#include <string>
#include <vector>

#include "core/engine.h"

namespace tiltbox {

void write_discs_vtp(const std::string& path, const DiscSnapshot& now, const DiscSnapshot& start);
void write_contacts_vtp(const std::string& path, const std::vector<Contact>& contacts, const DiscSnapshot& now);

}  // namespace tiltbox
