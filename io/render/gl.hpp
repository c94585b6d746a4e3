#pragma once
// OpenGL declarations for the render code. libOSMesa exports the GL entry points itself, so the
// prototypes are used directly (no loader library, no libGL).
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
