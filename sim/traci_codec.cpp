#include "traci_codec.hpp"

#include <bit>
#include <cstdint>
#include <type_traits>

#include "traci_constants.hpp"

namespace scadas::sim::traci {

namespace {

// Big-endian encoding of the TraCI wire types.
class Writer {
 public:
  void U8(int v) { s_.push_back(static_cast<char>(v & 0xFF)); }
  void I32(std::int32_t v) { Big(static_cast<std::uint32_t>(v), 4); }
  void F64(double v) { Big(std::bit_cast<std::uint64_t>(v), 8); }
  void Str(std::string_view v) {
    I32(static_cast<std::int32_t>(v.size()));
    s_ += v;
  }
  void Raw(std::string_view v) { s_ += v; }
  std::string& str() { return s_; }

 private:
  void Big(std::uint64_t u, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) s_.push_back(static_cast<char>((u >> (8 * i)) & 0xFF));
  }
  std::string s_;
};

// Big-endian decoding; every read checks that its bytes are there.
class Reader {
 public:
  explicit Reader(std::string_view s) : s_(s) {}
  bool U8(int* v) { return Read<std::uint8_t>(v); }
  bool I32(std::int32_t* v) { return Read<std::uint32_t>(v); }
  bool F64(double* v) { return Read<std::uint64_t>(v); }
  bool Str(std::string* v) {
    std::int32_t n = 0;
    if (!I32(&n) || n < 0 || static_cast<std::size_t>(n) > left()) return false;
    v->assign(s_.substr(p_, static_cast<std::size_t>(n)));
    p_ += static_cast<std::size_t>(n);
    return true;
  }
  // A ubyte that must equal `type`.
  bool Type(int type) {
    int t = 0;
    return U8(&t) && t == type;
  }
  bool Take(std::size_t n, std::string_view* v) {
    if (n > left()) return false;
    *v = s_.substr(p_, n);
    p_ += n;
    return true;
  }
  std::size_t left() const { return s_.size() - p_; }
  std::string_view Rest() const { return s_.substr(p_); }

 private:
  // Reads sizeof(U) big-endian bytes as U and stores them in *v: integers by
  // value (a negative int32 comes back through the cast), a double by its bits.
  template <typename U, typename T>
  bool Read(T* v) {
    if (sizeof(U) > left()) return false;
    U u = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) {
      u = static_cast<U>((u << 8) | static_cast<unsigned char>(s_[p_++]));
    }
    if constexpr (std::is_same_v<T, double>) {
      *v = std::bit_cast<double>(u);
    } else {
      *v = static_cast<T>(u);
    }
    return true;
  }
  std::string_view s_;
  std::size_t p_ = 0;
};

Status Malformed(const std::string& what) {
  return Status::Internal("malformed TraCI reply: " + what);
}

// One command: its id and the bytes after the id, bounded by its length.
struct Command {
  int id = 0;
  std::string_view content;
};

// Reads the command at the reader's position (short or extended length form).
bool NextCommand(Reader& r, Command* c) {
  int len = 0;
  if (!r.U8(&len)) return false;
  std::size_t header = 2;
  auto total = static_cast<std::size_t>(len);
  if (len == 0) {
    std::int32_t extended = 0;
    if (!r.I32(&extended) || extended < 6) return false;
    total = static_cast<std::size_t>(extended);
    header = 6;
  }
  return total >= header && r.U8(&c->id) && r.Take(total - header, &c->content);
}

// A command whose content opens with a ubyte and a string: the status (result
// and description) and a get response (variable and object id).
struct TaggedCommand {
  int id = 0;
  int tag = 0;
  std::string text;
  std::string_view rest;   // the content after them (a get's typed value)
  std::string_view after;  // the bytes after the command
};

bool ReadTagged(std::string_view bytes, TaggedCommand* c) {
  Reader r(bytes);
  Command raw;
  if (!NextCommand(r, &raw)) return false;
  Reader content(raw.content);
  if (!content.U8(&c->tag) || !content.Str(&c->text)) return false;
  c->id = raw.id;
  c->rest = content.Rest();
  c->after = r.Rest();
  return true;
}

// A variable command's payload: ubyte variable, string object id, then
// `typed` (a get's parameter or a set's value) as is.
std::string VariablePayload(int variable, std::string_view id, std::string_view typed) {
  Writer w;
  w.U8(variable);
  w.Str(id);
  w.Raw(typed);
  return std::move(w.str());
}

}  // namespace

std::string EncodeMessage(int cmd, std::string_view payload) {
  Writer command;
  if (payload.size() + 2 <= 255) {
    command.U8(static_cast<int>(payload.size() + 2));
  } else {
    command.U8(0);
    command.I32(static_cast<std::int32_t>(payload.size() + 6));
  }
  command.U8(cmd);
  command.Raw(payload);
  Writer message;
  message.I32(static_cast<std::int32_t>(command.str().size() + 4));
  message.Raw(command.str());
  return std::move(message.str());
}

std::string EncodeGetVersion() { return EncodeMessage(kCmdGetVersion, ""); }

std::string EncodeSimulationStep(double target_s) {
  Writer w;
  w.F64(target_s);
  return EncodeMessage(kCmdSimStep, w.str());
}

std::string EncodeClose() { return EncodeMessage(kCmdClose, ""); }

std::string EncodeGetVariable(int cmd, int variable, std::string_view id, std::string_view param) {
  return EncodeMessage(cmd, VariablePayload(variable, id, param));
}

std::string EncodeSetDouble(int cmd, int variable, std::string_view id, double value) {
  return EncodeMessage(cmd, VariablePayload(variable, id, EncodeTypedDouble(value)));
}

std::string EncodeSetInt(int cmd, int variable, std::string_view id, int value) {
  Writer typed;
  typed.U8(kTypeInteger);
  typed.I32(value);
  return EncodeMessage(cmd, VariablePayload(variable, id, typed.str()));
}

std::string EncodeChangeLane(std::string_view id, int lane, double duration_s) {
  Writer typed;
  typed.U8(kTypeCompound);
  typed.I32(2);
  typed.U8(kTypeByte);
  typed.U8(lane);
  typed.Raw(EncodeTypedDouble(duration_s));
  return EncodeMessage(kCmdSetVehicleVariable, VariablePayload(kChangeLane, id, typed.str()));
}

std::string EncodeTypedDouble(double value) {
  Writer w;
  w.U8(kTypeDouble);
  w.F64(value);
  return std::move(w.str());
}

Result<std::size_t> DecodeMessageLength(std::string_view first4) {
  Reader r(first4);
  std::int32_t total = 0;
  if (!r.I32(&total) || total < 4 || static_cast<std::size_t>(total) > kMaxMessageBytes) {
    return Malformed("bad message length");
  }
  return static_cast<std::size_t>(total) - 4;
}

Result<std::string_view> DecodeStatus(int cmd, std::string_view body) {
  TaggedCommand status;
  if (!ReadTagged(body, &status)) return Malformed("status");
  if (status.id != cmd) return Malformed("status for another command");
  if (status.tag == kResultNotImplemented) {
    return Status::Unimplemented("SUMO does not implement TraCI command " + std::to_string(cmd) +
                                 ": " + status.text);
  }
  if (status.tag != kResultOk) return Status::InvalidArgument("SUMO: " + status.text);
  return status.after;
}

Result<std::string_view> DecodeGetValue(std::string_view after_status, int response, int variable,
                                        std::string_view id) {
  TaggedCommand c;
  if (!ReadTagged(after_status, &c)) return Malformed("get response");
  if (c.id != response || c.tag != variable || c.text != id) {
    return Malformed("unexpected get response");
  }
  return c.rest;
}

Result<Version> DecodeVersion(std::string_view after_status) {
  Reader r(after_status);
  Command c;
  std::int32_t api = 0;
  Version v;
  if (!NextCommand(r, &c)) return Malformed("version");
  Reader content(c.content);
  if (!content.I32(&api) || !content.Str(&v.sumo)) return Malformed("version");
  v.api = api;
  return v;
}

Result<double> DecodeDouble(std::string_view value) {
  Reader r(value);
  double d = 0;
  if (!r.Type(kTypeDouble) || !r.F64(&d)) return Malformed("double");
  return d;
}

Result<int> DecodeInt(std::string_view value) {
  Reader r(value);
  std::int32_t i = 0;
  if (!r.Type(kTypeInteger) || !r.I32(&i)) return Malformed("int");
  return static_cast<int>(i);
}

Result<std::string> DecodeString(std::string_view value) {
  Reader r(value);
  std::string s;
  if (!r.Type(kTypeString) || !r.Str(&s)) return Malformed("string");
  return s;
}

Result<std::vector<std::string>> DecodeStringList(std::string_view value) {
  Reader r(value);
  std::int32_t n = 0;
  // Each entry takes at least its 4 length bytes: a larger count is garbage,
  // and must not be allocated.
  if (!r.Type(kTypeStringList) || !r.I32(&n) || n < 0 ||
      static_cast<std::size_t>(n) > r.left() / 4) {
    return Malformed("id list");
  }
  std::vector<std::string> ids(static_cast<std::size_t>(n));
  for (auto& s : ids) {
    if (!r.Str(&s)) return Malformed("id list entry");
  }
  return ids;
}

Result<Position2D> DecodePosition(std::string_view value) {
  Reader r(value);
  Position2D p;
  if (!r.Type(kTypePosition2D) || !r.F64(&p.x) || !r.F64(&p.y)) return Malformed("position");
  return p;
}

Result<std::optional<Leader>> DecodeLeader(std::string_view value) {
  Reader r(value);
  std::int32_t n = 0;
  Leader l;
  if (!r.Type(kTypeCompound) || !r.I32(&n) || n != 2 || !r.Type(kTypeString) || !r.Str(&l.id) ||
      !r.Type(kTypeDouble) || !r.F64(&l.gap_m)) {
    return Malformed("leader");
  }
  if (l.id.empty()) return std::optional<Leader>();
  return std::optional<Leader>(l);
}

}  // namespace scadas::sim::traci
