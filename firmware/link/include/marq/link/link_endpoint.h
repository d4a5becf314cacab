#pragma once
/// \file
/// One end of a link session: messages in, frames out, and back
/// (docs/gateway.md, "The link protocol"). The session belongs to the
/// handheld, not to the link: its sequence numbers run on when the
/// handheld moves to another link or another gateway, and attach() resumes
/// it there from what the peer says it has delivered.
///
/// - Messages up to maxMessageBytes() are cut into Data frames of the
///   session's frame size, the last without kFlagMore, and put together
///   again on the other end before they are delivered, in order, once.
/// - Every Data frame has the next sequence number (from 1). Every frame
///   carries the cumulative ack: the last frame of the last whole message
///   delivered. Acknowledging whole messages only is what lets another
///   gateway resume the session: it never has half a message to finish.
///   (So a message must fit the window, which is what bounds its size.)
///   A receiver owing `ackEvery` frames sends an Ack frame of its own when
///   no Data goes out to carry it, and pump() acknowledges whatever it
///   delivered when it runs out of frames to read: no ack waits for a timer.
/// - Back-pressure: at most `window` frames are unacknowledged (and never
///   more than the peer's advertised window). While they are, a message is
///   held in the one staging buffer and send() refuses the next (Busy):
///   the caller keeps it (the request session queues and sends it later).
///   A slow link therefore slows the sender down instead of growing queues.
/// - Frames stay in a ring until acknowledged, so a session resumed on a
///   new link sends again exactly the frames the peer has not delivered.
///
/// Ownership: the endpoint owns its buffers (made in the constructor:
/// window x frameBytes for the ring, maxMessageBytes() each for staging and
/// reassembly, 94 KiB with the defaults). It borrows the attached
/// transport, which must outlive the attachment (detach() or a Closed
/// pump()). The message a MessageSink receives is valid during the call.
///
/// Thread: none of its own; one thread calls everything.
/// Allocation: none after the constructor (send, pump, attach, detach).
/// Errors: a peer breaking the protocol (a gap, an ack of unsent frames, a
/// message over the limit) closes the attachment: pump() returns Closed
/// and protocolErrors counts it.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "marq/link/frame.h"
#include "marq/link/link_transport.h"

namespace marq::link {

struct EndpointOptions {
    /// The session's frame size (header included). Fixed for the whole
    /// session, so the frames in the ring can go again on any link: a link
    /// whose mtu() is smaller is refused by attach().
    std::size_t frameBytes = kUnixDefaultMtu;
    /// Unacknowledged frames in flight: 64 x 512 bytes is 32 KiB, about
    /// 250 ms of an LE link at 1M PHY (~130 kB/s of payload), enough to keep
    /// it busy across the peer's ack round trip. It also bounds a message:
    /// 64 x 496 payload bytes is 31,744 (maxMessageBytes()); a state
    /// request is a few hundred bytes, an exhibit's snapshot a few KiB.
    std::uint16_t window = 64;
    /// The receiver sends an Ack frame after this many unacknowledged Data
    /// frames when nothing else carries the ack.
    std::uint16_t ackEvery = 8;
};

struct EndpointStats {
    std::uint64_t messagesSent = 0, messagesDelivered = 0;
    std::uint64_t framesSent = 0, framesReceived = 0;
    /// Frames sent again on a new link (a resumed session).
    std::uint64_t framesResent = 0;
    /// Data frames received that were delivered before (a peer resending
    /// from an older ack); dropped.
    std::uint64_t duplicateFrames = 0;
    std::uint64_t acksSent = 0;
    /// send() refused a message: the window was full (back-pressure).
    std::uint64_t busy = 0;
    std::uint64_t protocolErrors = 0;
};

/// Where delivered messages go.
class MessageSink {
public:
    virtual ~MessageSink() = default;
    /// One whole message, in order, once; `message` is valid during the call.
    /// It must not call back into the endpoint's pump().
    virtual void onMessage(std::span<const std::byte> message) = 0;
};

class LinkEndpoint {
public:
    explicit LinkEndpoint(EndpointOptions options = {});
    LinkEndpoint(const LinkEndpoint&) = delete;
    LinkEndpoint& operator=(const LinkEndpoint&) = delete;

    enum class Offer : std::uint8_t {
        Accepted,  ///< framed (and sent as far as the window allows)
        Busy,      ///< a message still waits for the window: try again after pump()
        TooLarge,  ///< over maxMessageBytes(): never sent
    };

    // ---- The link -------------------------------------------------------
    /// Carries the session over `transport` from now on. `peerDelivered`:
    /// the peer's last delivered frame of ours (from the handshake); the
    /// frames after it are sent again. Returns false (and stays detached)
    /// when the transport's MTU is below the session's frame size, or
    /// `peerDelivered` is not a frame this end sent.
    bool attach(LinkTransport& transport, std::uint32_t peerDelivered);
    void detach() { transport_ = nullptr; }
    bool attached() const { return transport_ != nullptr; }

    // ---- Sending --------------------------------------------------------
    Offer send(std::span<const std::byte> message);
    /// True when send() would take a message now.
    bool canSend() const { return !staged_; }

    // ---- Progress -------------------------------------------------------
    /// Reads every frame the transport has, delivers whole messages to
    /// `sink`, sends what the window allows and the ack it owes. Done or
    /// WouldBlock: still attached. Closed: the link is gone (or the peer
    /// broke the protocol) and the endpoint detached itself; the session
    /// keeps its state for the next attach().
    IoStatus pump(MessageSink& sink);
    /// Frames wait for the transport to take them: poll fd() for writing.
    bool wantsWrite() const;

    // ---- Session state (what a gateway publishes, what a handshake says) --
    /// The peer's last Data frame delivered here as part of a whole
    /// message (what the ack says).
    std::uint32_t delivered() const { return whole_; }
    /// Our last Data frame the peer acknowledged.
    std::uint32_t acknowledged() const { return acked_; }
    /// The number our next Data frame gets.
    std::uint32_t nextSeq() const { return nextSeq_; }
    /// Starts a session taken over from elsewhere (a neighbour gateway's
    /// record): our next frame is `nextSeq`, the peer's frames up to
    /// `delivered` count as delivered. Only before the first send.
    void resumeAt(std::uint32_t nextSeq, std::uint32_t delivered);
    /// True when every frame sent was acknowledged and nothing is staged.
    bool idle() const { return acked_ + 1 == nextSeq_ && !staged_; }

    /// The largest message: window x (frameBytes - header).
    std::size_t maxMessageBytes() const {
        return std::size_t{options_.window} * (options_.frameBytes - kFrameHeaderBytes);
    }
    const EndpointStats& stats() const { return stats_; }
    const EndpointOptions& options() const { return options_; }

private:
    std::span<std::byte> slot(std::uint32_t seq);
    std::uint16_t slotLength(std::uint32_t seq) const;
    void cutFrames();
    IoStatus writeFrames();
    IoStatus writeAck();
    IoStatus readFrames(MessageSink& sink);
    bool takeFrame(std::span<const std::byte> frame, MessageSink& sink);
    std::uint16_t sendWindow() const;
    IoStatus fail();

    EndpointOptions options_;
    LinkTransport* transport_ = nullptr;
    std::vector<std::byte> ring_;
    std::vector<std::uint16_t> ringLengths_;
    std::vector<std::byte> staging_;
    bool staged_ = false;
    std::size_t stagedBytes_ = 0, stagedCut_ = 0;
    std::vector<std::byte> reassembly_;
    std::size_t reassembled_ = 0;
    std::vector<std::byte> rx_;
    std::vector<std::byte> ackFrame_;
    std::uint32_t nextSeq_ = 1;      // our next Data frame
    std::uint32_t acked_ = 0;        // ours the peer acknowledged
    std::uint32_t written_ = 0;      // ours written to the current transport
    std::uint32_t delivered_ = 0;    // the peer's frames taken, halves of messages included
    std::uint32_t whole_ = 0;        // the peer's frames of whole messages delivered
    std::uint32_t ackedToPeer_ = 0;  // the ack the peer last got from us
    std::uint16_t peerWindow_ = 0;
    EndpointStats stats_;
};

}  // namespace marq::link
