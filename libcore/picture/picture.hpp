// SVG picture of one assembly frame (study.md section 7, "a picture of an assembly with its
// force chains and voids"): disks coloured by species (rattlers paler), the contact network,
// force chains (line width proportional to the normal force) and, optionally, voids shaded by
// valence. Periodic images are drawn where disks, links or voids cross the cell boundary, and
// everything is clipped to the cell. Below the cell: the void valence key (with a topology) and
// a key of what is drawn: small / large disks, rattlers (with a topology), and chain samples at
// 1, 2, 4 mean normal forces (those at or above chain_threshold), as wide as the chains drawn.
//
// Inputs : Assembly, contacts (model.hpp conventions), optional Topology of the same frame.
// Output : the SVG document as a string (deterministic: fixed number formatting).
// Units  : the picture is drawn in cell units (x1 right, x2 up), scaled to `width_px`.
#pragma once
#include <string>
#include <vector>

#include "model/model.hpp"
#include "topology/topology.hpp"

namespace gran::picture {

struct Style {
  double width_px = 800;          // picture width; height follows the cell's aspect ratio
  bool disks = true;
  bool contacts = true;           // thin grey lines between centres (every contact)
  bool force_chains = true;       // lines of width proportional to f_n
  bool voids = true;              // valence shading (needs a topology)
  double chain_width = 0.1;       // line width (in mean diameters) of a contact carrying the mean f_n
  double chain_threshold = 1.0;   // draw chains for f_n >= threshold * mean f_n
  std::string title;              // optional caption (escaped)
};

// Fill colour of a void of valence m (3 lightest ... >= 8 darkest).
std::string valence_colour(int m);

std::string assembly_svg(const Assembly& a, const std::vector<Contact>& contacts,
                         const topology::Topology* topo, const Style& style = {});

}  // namespace gran::picture
