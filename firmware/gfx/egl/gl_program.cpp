#include "egl/gl_program.h"

#include <string>

#include "marq/base/error.h"

namespace marq::gfx::egl {
namespace {

GLuint compile(const char* name, GLenum type, const char* source) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok == GL_FALSE) {
        char log[1024] = {};
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        glDeleteShader(shader);
        throw Error(std::string("GLES2: the ") + name +
                    (type == GL_VERTEX_SHADER ? " vertex" : " fragment") +
                    " shader does not compile: " + log);
    }
    return shader;
}

}  // namespace

GlProgram::GlProgram(const char* name, const char* vertexSource, const char* fragmentSource) {
    const GLuint vertex = compile(name, GL_VERTEX_SHADER, vertexSource);
    const GLuint fragment = compile(name, GL_FRAGMENT_SHADER, fragmentSource);
    program_ = glCreateProgram();
    glAttachShader(program_, vertex);
    glAttachShader(program_, fragment);
    glLinkProgram(program_);
    glDeleteShader(vertex);
    glDeleteShader(fragment);
    GLint ok = GL_FALSE;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (ok == GL_FALSE) {
        char log[1024] = {};
        glGetProgramInfoLog(program_, sizeof log, nullptr, log);
        glDeleteProgram(program_);
        throw Error(std::string("GLES2: the ") + name + " program does not link: " + log);
    }
}

GlProgram::~GlProgram() { glDeleteProgram(program_); }

}  // namespace marq::gfx::egl
