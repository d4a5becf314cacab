#include "marq/link/link_endpoint.h"

#include <algorithm>
#include <cstring>

#include "byte_order.h"
#include "marq/base/error.h"

namespace marq::link {

LinkEndpoint::LinkEndpoint(EndpointOptions options) : options_(options) {
    if (options_.frameBytes < kMinFrameBytes || options_.frameBytes > kMaxFrameBytes)
        throw Error("link: a frame of " + std::to_string(options_.frameBytes) +
                    " bytes is outside " + std::to_string(kMinFrameBytes) + "-" +
                    std::to_string(kMaxFrameBytes));
    if (options_.window == 0) throw Error("link: a window of 0 frames sends nothing");
    options_.ackEvery = std::clamp<std::uint16_t>(options_.ackEvery, 1, options_.window);
    ring_.resize(std::size_t{options_.window} * options_.frameBytes);
    ringLengths_.resize(options_.window);
    staging_.resize(maxMessageBytes());
    reassembly_.resize(maxMessageBytes());
    rx_.resize(options_.frameBytes);
    ackFrame_.resize(kFrameHeaderBytes);
    peerWindow_ = options_.window;
}

std::span<std::byte> LinkEndpoint::slot(std::uint32_t seq) {
    const std::size_t index = (seq - 1) % options_.window;
    return {ring_.data() + index * options_.frameBytes, options_.frameBytes};
}

std::uint16_t LinkEndpoint::slotLength(std::uint32_t seq) const {
    return ringLengths_[(seq - 1) % options_.window];
}

bool LinkEndpoint::attach(LinkTransport& transport, std::uint32_t peerDelivered) {
    if (transport.mtu() < options_.frameBytes) return false;
    // The peer cannot have delivered what was never sent, nor less than it
    // acknowledged before: those frames have left the ring.
    if (peerDelivered >= nextSeq_ || peerDelivered < acked_) return false;
    transport_ = &transport;
    stats_.framesResent += std::min(written_, nextSeq_ - 1) - peerDelivered;
    acked_ = peerDelivered;
    written_ = peerDelivered;
    // The peer resends from our ack: a message half received is dropped
    // and comes again whole.
    delivered_ = whole_;
    reassembled_ = 0;
    // The handshake told the peer where we stand.
    ackedToPeer_ = whole_;
    peerWindow_ = options_.window;
    return true;
}

void LinkEndpoint::resumeAt(std::uint32_t nextSeq, std::uint32_t delivered) {
    if (nextSeq_ != 1 || staged_)
        throw Error("link: a session can take over a position only before it sends");
    nextSeq_ = std::max<std::uint32_t>(nextSeq, 1);
    acked_ = written_ = nextSeq_ - 1;
    delivered_ = whole_ = ackedToPeer_ = delivered;
}

std::uint16_t LinkEndpoint::sendWindow() const { return std::min(options_.window, peerWindow_); }

LinkEndpoint::Offer LinkEndpoint::send(std::span<const std::byte> message) {
    if (message.size() > maxMessageBytes()) return Offer::TooLarge;
    if (staged_) cutFrames();
    if (staged_) {
        ++stats_.busy;
        return Offer::Busy;
    }
    if (!message.empty()) std::memcpy(staging_.data(), message.data(), message.size());
    staged_ = true;
    stagedBytes_ = message.size();
    stagedCut_ = 0;
    ++stats_.messagesSent;
    cutFrames();
    if (transport_ != nullptr) writeFrames();
    return Offer::Accepted;
}

void LinkEndpoint::cutFrames() {
    const std::size_t payloadMax = options_.frameBytes - kFrameHeaderBytes;
    while (staged_ && nextSeq_ - 1 - acked_ < sendWindow()) {
        const std::size_t n = std::min(payloadMax, stagedBytes_ - stagedCut_);
        const bool more = stagedCut_ + n < stagedBytes_;
        const std::span<std::byte> frame = slot(nextSeq_);
        FrameHeader h;
        h.type = FrameType::Data;
        h.flags = more ? kFlagMore : 0;
        h.seq = nextSeq_;
        h.payloadBytes = static_cast<std::uint16_t>(n);
        encodeHeader(h, frame);
        if (n != 0) std::memcpy(frame.data() + kFrameHeaderBytes, staging_.data() + stagedCut_, n);
        ringLengths_[(nextSeq_ - 1) % options_.window] =
            static_cast<std::uint16_t>(kFrameHeaderBytes + n);
        ++nextSeq_;
        stagedCut_ += n;
        if (!more) staged_ = false;
    }
}

IoStatus LinkEndpoint::fail() {
    transport_ = nullptr;
    return IoStatus::Closed;
}

IoStatus LinkEndpoint::writeFrames() {
    while (written_ + 1 < nextSeq_) {
        const std::uint32_t seq = written_ + 1;
        const std::span<std::byte> frame = slot(seq).first(slotLength(seq));
        // The newest ack and window ride on every frame, resent ones too.
        detail::put32(frame.data() + 8, whole_);
        detail::put16(frame.data() + 12, options_.window);
        const IoStatus status = transport_->send(frame);
        if (status == IoStatus::WouldBlock) return status;
        if (status == IoStatus::Closed) return fail();
        written_ = seq;
        ackedToPeer_ = whole_;
        ++stats_.framesSent;
    }
    return IoStatus::Done;
}

IoStatus LinkEndpoint::writeAck() {
    if (whole_ == ackedToPeer_) return IoStatus::Done;
    FrameHeader h;
    h.type = FrameType::Ack;
    h.ack = whole_;
    h.window = options_.window;
    encodeHeader(h, ackFrame_);
    const IoStatus status = transport_->send(ackFrame_);
    if (status == IoStatus::Closed) return fail();
    if (status == IoStatus::Done) {
        ackedToPeer_ = whole_;
        ++stats_.acksSent;
    }
    return status;
}

bool LinkEndpoint::takeFrame(std::span<const std::byte> frame, MessageSink& sink) {
    const std::optional<FrameHeader> h = decodeHeader(frame);
    if (!h || (h->type != FrameType::Data && h->type != FrameType::Ack)) return false;
    if (h->ack > acked_) {
        if (h->ack >= nextSeq_) return false;  // an ack of frames never sent
        acked_ = h->ack;
        written_ = std::max(written_, acked_);
    }
    peerWindow_ = h->window;
    if (h->type == FrameType::Ack) return true;
    ++stats_.framesReceived;
    if (h->seq <= delivered_) {
        ++stats_.duplicateFrames;
        return true;
    }
    if (h->seq != delivered_ + 1) return false;  // a gap: a reliable link never has one
    const std::span<const std::byte> payload = payloadOf(frame);
    if (reassembled_ + payload.size() > reassembly_.size()) return false;
    if (!payload.empty())
        std::memcpy(reassembly_.data() + reassembled_, payload.data(), payload.size());
    reassembled_ += payload.size();
    delivered_ = h->seq;
    if ((h->flags & kFlagMore) == 0) {
        whole_ = delivered_;
        const std::size_t bytes = reassembled_;
        reassembled_ = 0;
        ++stats_.messagesDelivered;
        sink.onMessage(std::span<const std::byte>(reassembly_.data(), bytes));
    }
    return true;
}

IoStatus LinkEndpoint::readFrames(MessageSink& sink) {
    for (;;) {
        const Received r = transport_->receive(rx_);
        if (r.status == IoStatus::WouldBlock) return IoStatus::Done;
        if (r.status == IoStatus::Closed) return fail();
        if (!takeFrame(std::span<const std::byte>(rx_.data(), r.bytes), sink)) {
            ++stats_.protocolErrors;
            return fail();
        }
        // A long burst: acknowledge on the way, so the sender's window
        // opens before the burst ends.
        if (whole_ - ackedToPeer_ >= options_.ackEvery && writeAck() == IoStatus::Closed)
            return IoStatus::Closed;
        if (transport_ == nullptr) return IoStatus::Closed;
    }
}

IoStatus LinkEndpoint::pump(MessageSink& sink) {
    if (transport_ == nullptr) return IoStatus::Closed;
    if (readFrames(sink) == IoStatus::Closed) return IoStatus::Closed;
    if (transport_->flush() == IoStatus::Closed) return fail();
    cutFrames();
    const IoStatus written = writeFrames();
    if (written == IoStatus::Closed) return IoStatus::Closed;
    if (writeAck() == IoStatus::Closed) return IoStatus::Closed;
    return written;
}

bool LinkEndpoint::wantsWrite() const {
    return transport_ != nullptr &&
           (written_ + 1 < nextSeq_ || whole_ != ackedToPeer_ || transport_->pendingOutput());
}

}  // namespace marq::link
