#include "analysis/vtk_writer.h"

#include <functional>
#include <sstream>

#include "core/outputs.h"

namespace tiltbox {
namespace {

void header(std::ostringstream& o, std::size_t points, std::size_t verts, std::size_t lines) {
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
    << "<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << verts << "\" NumberOfLines=\"" << lines
    << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
}

void footer(std::ostringstream& o) { o << "</Piece>\n</PolyData>\n</VTKFile>\n"; }

void array(std::ostringstream& o, const char* type, const char* name, int components, std::size_t n,
           const std::function<void(std::size_t)>& write_one) {
  o << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\"" << components
    << "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    write_one(i);
    o << '\n';
  }
  o << "</DataArray>\n";
}

// Connectivity and offsets of `n` cells of `size` consecutive points each.
void cells(std::ostringstream& o, const char* kind, std::size_t n, int size) {
  o << '<' << kind << ">\n";
  array(o, "Int64", "connectivity", 1, n, [&](std::size_t i) {
    for (int k = 0; k < size; ++k) o << (k ? " " : "") << i * static_cast<std::size_t>(size) + static_cast<std::size_t>(k);
  });
  array(o, "Int64", "offsets", 1, n, [&](std::size_t i) { o << (i + 1) * static_cast<std::size_t>(size); });
  o << "</" << kind << ">\n";
}

}  // namespace

void write_discs_vtp(const std::string& path, const DiscSnapshot& now, const DiscSnapshot& start) {
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (now.active[i]) ids.push_back(i);
  }
  std::ostringstream o;
  o.precision(9);
  header(o, ids.size(), ids.size(), 0);
  o << "<Points>\n";
  array(o, "Float64", "Points", 3, ids.size(),
        [&](std::size_t k) { o << now.position[ids[k]].x() << ' ' << now.position[ids[k]].y() << " 0"; });
  o << "</Points>\n";
  cells(o, "Verts", ids.size(), 1);
  o << "<PointData Scalars=\"displacement_m\">\n";
  array(o, "Int64", "id", 1, ids.size(), [&](std::size_t k) { o << ids[k]; });
  array(o, "Float64", "radius", 1, ids.size(), [&](std::size_t k) { o << now.radius[ids[k]]; });
  array(o, "Float64", "displacement_m", 1, ids.size(),
        [&](std::size_t k) { o << (now.position[ids[k]] - start.position[ids[k]]).norm(); });
  array(o, "Float64", "displacement", 3, ids.size(), [&](std::size_t k) {
    const Vec2 u = now.position[ids[k]] - start.position[ids[k]];
    o << u.x() << ' ' << u.y() << " 0";
  });
  array(o, "Float64", "velocity", 3, ids.size(),
        [&](std::size_t k) { o << now.velocity[ids[k]].x() << ' ' << now.velocity[ids[k]].y() << " 0"; });
  array(o, "UInt8", "fixed", 1, ids.size(), [&](std::size_t k) { o << static_cast<int>(now.fixed[ids[k]]); });
  o << "</PointData>\n";
  footer(o);
  write_file_atomically(path, o.str());
}

void write_contacts_vtp(const std::string& path, const std::vector<Contact>& contacts, const DiscSnapshot& now) {
  std::ostringstream o;
  o.precision(9);
  const std::size_t n = contacts.size();
  header(o, 2 * n, 0, n);
  o << "<Points>\n";
  array(o, "Float64", "Points", 3, 2 * n, [&](std::size_t k) {
    const Contact& c = contacts[k / 2];
    const Vec2 a = now.position[static_cast<std::size_t>(c.a)];
    const Vec2 p = k % 2 == 0 ? a : Vec2(a + c.branch);
    o << p.x() << ' ' << p.y() << " 0";
  });
  o << "</Points>\n";
  cells(o, "Lines", n, 2);
  o << "<CellData Scalars=\"normal_force_n\">\n";
  array(o, "Float64", "normal_force_n", 1, n, [&](std::size_t k) { o << contacts[k].normal_force; });
  array(o, "Float64", "tangential_force_n", 1, n, [&](std::size_t k) { o << contacts[k].tangential_force; });
  array(o, "Float64", "adhesion_force_n", 1, n, [&](std::size_t k) { o << contacts[k].adhesion_force; });
  array(o, "Float64", "normal", 3, n,
        [&](std::size_t k) { o << contacts[k].normal.x() << ' ' << contacts[k].normal.y() << " 0"; });
  array(o, "UInt8", "sliding", 1, n, [&](std::size_t k) { o << (contacts[k].sliding ? 1 : 0); });
  array(o, "UInt8", "wall", 1, n, [&](std::size_t k) { o << (contacts[k].b.kind == BodyRef::Kind::Segment ? 1 : 0); });
  array(o, "Float64", "age_s", 1, n, [&](std::size_t k) { o << contacts[k].age_s; });
  o << "</CellData>\n";
  footer(o);
  write_file_atomically(path, o.str());
}

}  // namespace tiltbox
