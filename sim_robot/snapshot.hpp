#pragma once
// Orthographic drawings of the scene from its collision primitives (OpenCV): side, front and top
// views side by side, far shapes first so that near ones cover them.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim_robot/sim_world.hpp"

namespace tether {

struct SnapshotOptions {
  int view_size_px = 480;  // each view is square
  /// Metres shown across a view; 0 fits the robot (and what is near it) automatically.
  double field_of_view_m = 0.0;
  double ground_height = 0.0;
};

/// The three views of the shapes, one image (3 * view_size_px wide), with a caption.
cv::Mat renderOrthographicViews(const std::vector<SceneShape>& shapes,
                                const SnapshotOptions& options, const std::string& caption);

/// Renders the world's current scene and writes it as PNG; throws std::runtime_error naming the
/// file if it cannot be written.
void saveSnapshot(const SimWorld& world, const std::string& png_path,
                  const SnapshotOptions& options = {});

}  // namespace tether
