#pragma once
//! Internal to viewer/: value types other modules own, drawn when their headers are in the tree
//! (ErrorField from the metrics module, Atlas from the atlas module). Without them the viewer
//! builds and simply does not know those types.
#if __has_include("nodes/metrics/metrics.h")
#include "nodes/metrics/metrics.h"
#define PATINA_VIEWER_ERROR_FIELD 1
#else
#define PATINA_VIEWER_ERROR_FIELD 0
#endif

#if __has_include("nodes/paint/atlas.h")
#include "nodes/paint/atlas.h"
#define PATINA_VIEWER_ATLAS 1
#else
#define PATINA_VIEWER_ATLAS 0
#endif
