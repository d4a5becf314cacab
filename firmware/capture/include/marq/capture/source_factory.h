#pragma once
/// \file
/// Opens the frame source a SourceConfig describes, the way
/// track::createTracker and gfx::createCompositor create their backends.

#include <memory>
#include <vector>

#include "marq/capture/frame_source.h"
#include "marq/capture/source_config.h"

namespace marq::capture {

/// The source `config` describes, turned by RotatingSource when it asks for
/// a quarter turn. Ownership passes to the caller. Throws marq::Error
/// naming what is wrong: no file for a recording, a device that cannot be
/// opened, or a backend this build does not have (with how to build it).
/// source.type auto looks for its camera here (camera_list.h firstCamera()),
/// and fails when there is none.
std::unique_ptr<FrameSource> openSource(const SourceConfig& config);

/// The kinds this build can open (libcamera only with MARQ_WITH_LIBCAMERA).
std::vector<SourceKind> availableSourceKinds();

}  // namespace marq::capture
