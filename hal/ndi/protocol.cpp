#include "ogpoe/hal/ndi/protocol.hpp"

#include <cmath>
#include <cstring>

namespace ogpoe::hal::ndi {

namespace {
void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void put_f32(std::uint8_t* p, float f) noexcept {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  put_u32(p, u);
}
float get_f32(const std::uint8_t* p) noexcept {
  const std::uint32_t u = get_u32(p);
  float f = 0.0F;
  std::memcpy(&f, &u, 4);
  return f;
}
bool printable(std::uint8_t b) noexcept {
  return b >= 0x20 && b <= 0x7E;
}
constexpr char kHex[] = "0123456789ABCDEF";
void hex4(std::uint16_t v, std::uint8_t* out) noexcept {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(kHex[(v >> (12 - 4 * i)) & 0xF]);
}
}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t len, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < len; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ data[i]);
    for (int b = 0; b < 8; ++b)
      crc = (crc & 1U) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001U)
                       : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

const char* to_string(BxError e) noexcept {
  switch (e) {
    case BxError::Ok:
      return "ok";
    case BxError::TooShort:
      return "too short";
    case BxError::TooManyHandles:
      return "too many handles";
    case BxError::BadStatus:
      return "bad handle status";
    case BxError::TrailingBytes:
      return "trailing bytes";
    case BxError::NonFinite:
      return "non-finite transform";
  }
  return "unknown";
}

BxError decode_bx(const std::uint8_t* body, std::size_t len, BxReply& out) noexcept {
  out = BxReply{};
  if (body == nullptr || len < 3) return BxError::TooShort;
  std::size_t p = 0;
  const std::uint8_t n = body[p++];
  if (n > kMaxHandles) return BxError::TooManyHandles;
  for (std::uint8_t i = 0; i < n; ++i) {
    if (len - p < 2) return BxError::TooShort;
    HandleRecord& h = out.handles[i];
    h.handle = body[p++];
    const std::uint8_t st = body[p++];
    if (st != 0x01 && st != 0x02 && st != 0x04) return BxError::BadStatus;
    h.status = static_cast<HandleStatus>(st);
    if (h.status == HandleStatus::Valid) {
      if (len - p < 32) return BxError::TooShort;
      float v[8];
      for (int k = 0; k < 8; ++k) {
        v[k] = get_f32(&body[p]);
        p += 4;
        if (!std::isfinite(v[k])) return BxError::NonFinite;
      }
      for (int k = 0; k < 4; ++k) h.q[k] = v[k];
      for (int k = 0; k < 3; ++k) h.position_mm[k] = v[4 + k];
      h.rms_error_mm = v[7];
    }
    if (h.status != HandleStatus::Disabled) {
      if (len - p < 8) return BxError::TooShort;
      h.port_status = get_u32(&body[p]);
      h.frame_number = get_u32(&body[p + 4]);
      p += 8;
    }
  }
  if (len - p < 2) return BxError::TooShort;
  out.system_status = get_u16(&body[p]);
  p += 2;
  if (p != len) return BxError::TrailingBytes;
  out.handle_count = n;
  return BxError::Ok;
}

std::size_t encode_bx(const BxReply& in, std::uint8_t* out, std::size_t capacity) noexcept {
  if (in.handle_count > kMaxHandles) return 0;
  std::uint8_t body[kMaxBodyBytes];
  std::size_t p = 0;
  body[p++] = in.handle_count;
  for (std::uint8_t i = 0; i < in.handle_count; ++i) {
    const HandleRecord& h = in.handles[i];
    body[p++] = h.handle;
    body[p++] = static_cast<std::uint8_t>(h.status);
    if (h.status == HandleStatus::Valid) {
      for (int k = 0; k < 4; ++k, p += 4) put_f32(&body[p], h.q[k]);
      for (int k = 0; k < 3; ++k, p += 4) put_f32(&body[p], h.position_mm[k]);
      put_f32(&body[p], h.rms_error_mm);
      p += 4;
    }
    if (h.status != HandleStatus::Disabled) {
      put_u32(&body[p], h.port_status);
      put_u32(&body[p + 4], h.frame_number);
      p += 8;
    }
  }
  put_u16(&body[p], in.system_status);
  p += 2;
  const std::size_t total = kBinaryHeaderBytes + p + 2;
  if (out == nullptr || capacity < total) return 0;
  out[0] = kBinaryStart0;
  out[1] = kBinaryStart1;
  put_u16(&out[2], static_cast<std::uint16_t>(p));
  put_u16(&out[4], crc16(out, 4));
  std::memcpy(&out[6], body, p);
  put_u16(&out[6 + p], crc16(body, p));
  return total;
}

std::size_t encode_ascii_reply(const char* text, std::uint8_t* out, std::size_t capacity) noexcept {
  const std::size_t n = text != nullptr ? std::strlen(text) : 0;
  if (out == nullptr || capacity < n + 5 || n > kMaxAsciiBytes) return 0;
  std::memcpy(out, text, n);
  hex4(crc16(out, n), &out[n]);
  out[n + 4] = '\r';
  return n + 5;
}

std::size_t encode_command(const char* name, const char* args, std::uint8_t* out,
                           std::size_t capacity) noexcept {
  if (name == nullptr || out == nullptr) return 0;
  const std::size_t nn = std::strlen(name);
  const std::size_t na = args != nullptr ? std::strlen(args) : 0;
  const std::size_t total = nn + 1 + na + 5;
  if (capacity < total || total > kMaxAsciiBytes) return 0;
  std::memcpy(out, name, nn);
  out[nn] = ':';
  if (na > 0) std::memcpy(&out[nn + 1], args, na);
  hex4(crc16(out, nn + 1 + na), &out[nn + 1 + na]);
  out[total - 1] = '\r';
  return total;
}

bool parse_hex(const char* s, std::size_t n, std::uint32_t& out) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[i];
    std::uint32_t d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<std::uint32_t>(c - '0');
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<std::uint32_t>(c - 'A' + 10);
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<std::uint32_t>(c - 'a' + 10);
    } else {
      return false;
    }
    v = (v << 4) | d;
  }
  out = v;
  return true;
}

bool Reply::is_error() const noexcept {
  return kind == Kind::Ascii && len >= 7 && std::memcmp(data, "ERROR", 5) == 0;
}

std::uint8_t Reply::error_code() const noexcept {
  std::uint32_t v = 0;
  if (!is_error() || !parse_hex(reinterpret_cast<const char*>(&data[5]), 2, v)) return 0;
  return static_cast<std::uint8_t>(v);
}

bool Reply::is(const char* text) const noexcept {
  return kind == Kind::Ascii && text != nullptr && std::strlen(text) == len &&
         std::memcmp(data, text, len) == 0;
}

std::size_t ReplyParser::feed(const std::uint8_t* data, std::size_t n) noexcept {
  const std::size_t room = kBufferBytes - len_;
  const std::size_t take = n < room ? n : room;
  if (take > 0) std::memcpy(&buf_[len_], data, take);
  len_ += take;
  counters_.bytes_in += take;
  counters_.overflow_bytes += n - take;
  return take;
}

void ReplyParser::drop(std::size_t n, bool garbage) noexcept {
  if (n > len_) n = len_;
  std::memmove(buf_, &buf_[n], len_ - n);
  len_ -= n;
  if (garbage) counters_.garbage_bytes += n;
  suppress_ = suppress_ > n ? suppress_ - n : 0;
}

bool ReplyParser::next(Reply& out) noexcept {
  while (len_ > 0) {
    if (buf_[0] == kBinaryStart0) {
      if (len_ < 2) return false;
      if (buf_[1] != kBinaryStart1) {
        drop(1, true);
        continue;
      }
      if (len_ < kBinaryHeaderBytes) return false;
      const std::uint16_t body_len = get_u16(&buf_[2]);
      if (crc16(buf_, 4) != get_u16(&buf_[4])) {
        if (suppress_ == 0) ++counters_.crc_errors;
        if (suppress_ < kBinaryHeaderBytes) suppress_ = kBinaryHeaderBytes;
        drop(1, true);
        continue;
      }
      if (body_len > kMaxBodyBytes) {
        drop(1, true);
        continue;
      }
      const std::size_t total = kBinaryHeaderBytes + body_len + 2;
      if (len_ < total) return false;
      if (crc16(&buf_[6], body_len) != get_u16(&buf_[6 + body_len])) {
        if (suppress_ == 0) ++counters_.crc_errors;
        if (suppress_ < total) suppress_ = total;
        drop(1, true);
        continue;
      }
      out.kind = Reply::Kind::Binary;
      std::memcpy(out.data, &buf_[6], body_len);
      out.len = body_len;
      out.wire_bytes = total;
      drop(total, false);
      ++counters_.binary_replies;
      return true;
    }
    if (!printable(buf_[0])) {
      drop(1, true);
      continue;
    }
    // ASCII: printable run up to CR.
    std::size_t i = 0;
    while (i < len_ && printable(buf_[i]) && i <= kMaxAsciiBytes + 4) ++i;
    if (i == len_) return false;  // incomplete (no terminator yet)
    if (buf_[i] != '\r' || i > kMaxAsciiBytes + 4) {
      drop(i, true);  // run ended by a non-printable byte or too long: garbage
      continue;
    }
    std::uint32_t crc = 0;
    if (i < 5 || !parse_hex(reinterpret_cast<const char*>(&buf_[i - 4]), 4, crc) ||
        crc16(buf_, i - 4) != crc) {
      if (suppress_ == 0) ++counters_.crc_errors;
      if (suppress_ < i + 1) suppress_ = i + 1;
      drop(1, true);  // rescan: a valid reply may start inside this run
      continue;
    }
    out.kind = Reply::Kind::Ascii;
    out.len = i - 4;
    std::memcpy(out.data, buf_, out.len);
    out.data[out.len] = 0;
    out.wire_bytes = i + 1;
    drop(i + 1, false);
    ++counters_.ascii_replies;
    return true;
  }
  return false;
}

}  // namespace ogpoe::hal::ndi
