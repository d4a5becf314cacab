#include "marq/capture/frame_source.h"

namespace marq::capture {

bool nextFrame(FrameSource& source, FrameRef& frame) {
    for (;;) {
        switch (source.next(frame, FrameSource::kForever)) {
            case NextResult::Frame: return true;
            case NextResult::Ended: return false;
            case NextResult::NotYet: break;  // a live source between reconnect attempts
        }
    }
}

}  // namespace marq::capture
