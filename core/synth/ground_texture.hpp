// Ground textures for the synthetic scenes. A texture is CV_8UC3 (BGR), square or not, and
// tileable: texture pixel (u, v) (pixel-centre convention) shows the ground point
// x = u * m_per_px, y = -v * m_per_px, and the texture repeats with its own size.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "core/synth/scenario.hpp"

namespace aw::synth {

// Farmland seen from a few hundred metres: fields as convex parcels of crops, soil, meadow and
// woods (with crop rows and multi-scale colour variation), roads and tracks on the parcel
// boundaries, hedgerows and single trees with shadows, villages of houses with two-tone roofs and
// shadows. size_px x size_px, deterministic from seed.
cv::Mat MakeProceduralGround(const GroundSpec& spec, uint64_t seed);

// A photograph (spec.photo_path) made tileable by mirroring (2x its size, cropped to a multiple
// of 64). Throws aw::Error(kInputError) naming `source`, the key and the file when unreadable.
cv::Mat LoadPhotoGround(const GroundSpec& spec, const std::string& source);

// Dispatches on spec.kind.
cv::Mat MakeGroundTexture(const GroundSpec& spec, uint64_t seed, const std::string& source);

}  // namespace aw::synth
