// Periodic (toroidal) cell helpers: minimum image in a deformed cell, wrapping with image flags.
//
// Inputs/outputs are plain model types (Cell, Vec2, Image). Convention (model.hpp): x = H s with s
// the reduced coordinate; an image shift k (integer pair) moves a point by H k.
//
// Minimum image is taken in reduced coordinates: ds = H^-1 dx, k = -round(ds), dx' = H (ds + k).
// This is exact for a rectangular cell; for a sheared cell it returns the nearest image in the
// reduced metric, which is the true nearest image whenever |dx'| < half the smallest face-to-face
// width (the only case DEM contacts need; callers check the cutoff against half_width()).
#pragma once
#include "model/model.hpp"

namespace gran::geometry {

// Minimum-image branch vector from a to b: returns l = b + H*shift - a, writes shift if non-null.
Vec2 min_image(const Cell& cell, const Vec2& a, const Vec2& b, Image* shift = nullptr);

// Same on a reduced difference ds = s_b - s_a (already in reduced coordinates).
Vec2 min_image_reduced(const Cell& cell, const Vec2& ds, Image* shift = nullptr);

// Wraps a real position into the cell [0,1)^2 (reduced) and adds the number of wraps to image,
// so that x + H*image (unwrapped position) is unchanged.
void wrap(const Cell& cell, Vec2& x, Image& image);

// Wraps a reduced coordinate into [0,1)^2, adding the wraps to image.
void wrap_reduced(Vec2& s, Image& image);

// Face-to-face widths of the cell (distance between opposite edges): w_k = A / |h_other|.
Vec2 face_widths(const Cell& cell);

// Half the smallest face-to-face width: branch vectors shorter than this are unambiguous.
double half_width(const Cell& cell);

// Unwrapped position x + H*image.
inline Vec2 unwrapped(const Cell& cell, const Vec2& x, const Image& image) {
  return x + cell.image_offset(image);
}

}  // namespace gran::geometry
