// The one place GL headers are included. libOSMesa exports every gl* entry point, so calls are
// linked against it directly (no loader); libGL must never be linked (its GLVND stubs would
// swallow the calls). Internal to bpm2d_render.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
