#pragma once
/// \file
/// A linked GLES2 program from vertex and fragment source; compile and link
/// errors throw marq::Error with the driver's log.

#include <GLES2/gl2.h>

namespace marq::gfx::egl {

class GlProgram {
public:
    GlProgram(const char* name, const char* vertexSource, const char* fragmentSource);
    ~GlProgram();
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;

    GLuint id() const { return program_; }
    GLint uniform(const char* name) const { return glGetUniformLocation(program_, name); }
    GLint attribute(const char* name) const { return glGetAttribLocation(program_, name); }

private:
    GLuint program_ = 0;
};

}  // namespace marq::gfx::egl
