// The artefacts of an Intel RealSense D435 applied to an ideal depth image (docs/robot.md
// "The sensor"), each switchable in scenario::DepthNoiseParams and seeded through legi::Rng.
#pragma once

#include "legi/common/depth_image.h"
#include "legi/common/rng.h"
#include "legi/scenario/camera_params.h"

namespace legi::sensor {

// RMS depth error at depth z: sigma_z = z^2 * subpixel / (f * B), f * B scaled from the 848 px
// wide mode to width_px; metre.
double AxialSigmaM(const scenario::DepthNoiseParams& p, double z_m, int width_px);

// f * B in pixel metre at width_px (the disparity of a point at 1 m, in pixel)
double FocalBaselinePxM(const scenario::DepthNoiseParams& p, int width_px);

// In place, on an image whose invalid pixels are 0, in this order:
// - flying pixels: a valid pixel whose depth differs from a valid 4-neighbour's by more than
//   flying_edge_m gets, with flying_probability, a depth drawn uniformly between its own and
//   that neighbour's (the one with the largest jump);
// - axial noise: Gaussian with AxialSigmaM of the ideal depth;
// - quantisation to depth_unit_m;
// - invalid (0) below min_depth_m or beyond max_depth_m;
// - dead band: column u invalid when u < f * B / z, where the right imager cannot see what
//   the left (reference) imager sees; about 22 px at 1 m, 55 px at 0.4 m for 848 px.
// Does nothing when p.enabled is false.
void ApplyD435Noise(const scenario::DepthNoiseParams& p, Rng& rng, DepthImage* image);

}  // namespace legi::sensor
