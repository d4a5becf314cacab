#include "egl/egl_context.h"

#include <EGL/egl.h>
#include <GLES2/gl2.h>

#include <cstring>
#include <sstream>

namespace marq::gfx::egl {

bool extensionListHas(const std::string& list, const char* name) {
    const std::size_t n = std::strlen(name);
    for (std::size_t pos = list.find(name); pos != std::string::npos;
         pos = list.find(name, pos + 1)) {
        const bool startOk = pos == 0 || list[pos - 1] == ' ';
        const bool endOk = pos + n == list.size() || list[pos + n] == ' ';
        if (startOk && endOk) return true;
    }
    return false;
}

std::string eglErrorText(const std::string& what) {
    std::ostringstream out;
    out << "EGL: " << what << " failed (error 0x" << std::hex << eglGetError() << ")";
    return out.str();
}

bool EglContext::hasGlExtension(const char* name) const {
    return extensionListHas(glExtensions_, name);
}
bool EglContext::hasEglExtension(const char* name) const {
    return extensionListHas(eglExtensions_, name);
}

void EglContext::readGlStrings() {
    const auto* rendererName = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    renderer_ = rendererName != nullptr ? rendererName : "?";
    const auto* extensions = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
    glExtensions_ = extensions != nullptr ? extensions : "";
}

}  // namespace marq::gfx::egl
