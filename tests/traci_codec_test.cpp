// The TraCI codec on bytes alone, no SUMO: commands encode to the byte layout
// of the TraCI protocol (sumo.dlr.de/docs/TraCI/Protocol.html), hand-built
// replies decode to typed values, and truncated or garbage replies are a
// kInternal error, never a crash or a huge allocation.
#include "traci_codec.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <random>
#include <string>

#include "traci_constants.hpp"

namespace scadas::sim::traci {
namespace {

// The ids as the protocol documents them: the codec takes them from SUMO's
// header, these tests write the bytes out by hand.
static_assert(kCmdGetVersion == 0x00 && kCmdSimStep == 0x02 && kCmdClose == 0x7F);
static_assert(kCmdGetVehicleVariable == 0xA4 && kResponseGetVehicleVariable == 0xB4);
static_assert(kCmdSetVehicleVariable == 0xC4 && kSpeed == 0x40 && kLeader == 0x68);
static_assert(kLaneChangeMode == 0xB6 && kTypeDouble == 0x0B && kTypeInteger == 0x09);

std::string Bytes(std::initializer_list<int> bytes) {
  std::string s;
  for (int b : bytes) s.push_back(static_cast<char>(b));
  return s;
}

// What the encoders return, as hex, so a failure shows the bytes.
std::string Hex(const std::string& s) {
  static const char* kDigits = "0123456789abcdef";
  std::string h;
  for (unsigned char c : s) {
    if (!h.empty()) h += ' ';
    h += kDigits[c >> 4];
    h += kDigits[c & 0xF];
  }
  return h;
}

const std::string kEgo = Bytes({0, 0, 0, 3, 'e', 'g', 'o'});  // string "ego"

TEST(TraciCodec, VersionAndCloseAreBareCommands) {
  // int32 total length 6, then command length 2 and the id.
  EXPECT_EQ(Hex(EncodeGetVersion()), "00 00 00 06 02 00");
  EXPECT_EQ(Hex(EncodeClose()), "00 00 00 06 02 7f");
}

TEST(TraciCodec, SimulationStepCarriesTheTargetTimeAsABigEndianDouble) {
  // 60.0 is 0x404E000000000000.
  EXPECT_EQ(Hex(EncodeSimulationStep(60)), "00 00 00 0e 0a 02 40 4e 00 00 00 00 00 00");
}

TEST(TraciCodec, GetVehicleSpeedIsVariableThenObjectId) {
  EXPECT_EQ(EncodeGetVariable(kCmdGetVehicleVariable, kSpeed, "ego"),
            Bytes({0, 0, 0, 14, 10, 0xA4, 0x40}) + kEgo);
}

TEST(TraciCodec, GetLeaderAppendsTheTypedLookAhead) {
  // 200.0 is 0x4069000000000000.
  EXPECT_EQ(
      EncodeGetVariable(kCmdGetVehicleVariable, kLeader, "ego", EncodeTypedDouble(200)),
      Bytes({0, 0, 0, 23, 19, 0xA4, 0x68}) + kEgo + Bytes({0x0B, 0x40, 0x69, 0, 0, 0, 0, 0, 0}));
}

TEST(TraciCodec, SetSpeedAndLaneChangeModeCarryTypedValues) {
  // 10.0 is 0x4024000000000000.
  EXPECT_EQ(
      EncodeSetDouble(kCmdSetVehicleVariable, kSpeed, "ego", 10),
      Bytes({0, 0, 0, 23, 19, 0xC4, 0x40}) + kEgo + Bytes({0x0B, 0x40, 0x24, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(EncodeSetInt(kCmdSetVehicleVariable, kLaneChangeMode, "ego", 1),
            Bytes({0, 0, 0, 19, 15, 0xC4, 0xB6}) + kEgo + Bytes({0x09, 0, 0, 0, 1}));
}

TEST(TraciCodec, LongCommandUsesTheExtendedLengthForm) {
  std::string id(300, 'x');  // payload 1 + 4 + 300 = 305 bytes
  std::string m = EncodeGetVariable(kCmdGetVehicleVariable, kSpeed, id);
  ASSERT_EQ(m.size(), 4u + 6u + 305u);
  // Message length 315 (0x13B); length byte 0, int32 311 (0x137), then the id.
  EXPECT_EQ(Hex(m.substr(0, 11)), "00 00 01 3b 00 00 00 01 37 a4 40");
}

// A reply body (after the length prefix): status for `cmd`, then `rest`.
std::string Reply(int cmd, int result, const std::string& description, const std::string& rest) {
  auto n = static_cast<int>(description.size());
  return Bytes({7 + n, cmd, result, 0, 0, 0, n}) + description + rest;
}

// The response command to "get speed of ego": 12.5 m/s (0x4029000000000000).
const std::string kSpeedResponse =
    Bytes({19, 0xB4, 0x40}) + kEgo + Bytes({0x0B, 0x40, 0x29, 0, 0, 0, 0, 0, 0});

TEST(TraciCodec, DecodesAGetSpeedReply) {
  std::string body = Reply(0xA4, 0x00, "", kSpeedResponse);
  Result<std::size_t> length =
      DecodeMessageLength(Bytes({0, 0, 0, static_cast<int>(body.size() + 4)}));
  ASSERT_TRUE(length.ok()) << length.status().ToString();
  EXPECT_EQ(*length, body.size());
  Result<std::string_view> after = DecodeStatus(kCmdGetVehicleVariable, body);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  Result<std::string_view> value =
      DecodeGetValue(*after, kResponseGetVehicleVariable, kSpeed, "ego");
  ASSERT_TRUE(value.ok()) << value.status().ToString();
  Result<double> speed = DecodeDouble(*value);
  ASSERT_TRUE(speed.ok());
  EXPECT_EQ(*speed, 12.5);
}

TEST(TraciCodec, DecodesVersionAndTypedValues) {
  Result<Version> v = DecodeVersion(Bytes({19, 0x00, 0, 0, 0, 21, 0, 0, 0, 9}) + "SUMO 1.18");
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(v->api, 21);
  EXPECT_EQ(v->sumo, "SUMO 1.18");
  EXPECT_EQ(*DecodeInt(Bytes({0x09, 0xFF, 0xFF, 0xFF, 0xFE})), -2);
  EXPECT_EQ(*DecodeString(Bytes({0x0C}) + kEgo), "ego");
  Result<std::vector<std::string>> ids =
      DecodeStringList(Bytes({0x0E, 0, 0, 0, 2}) + kEgo + Bytes({0, 0, 0, 1, 'a'}));
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids, (std::vector<std::string>{"ego", "a"}));
  // 1.0 is 0x3FF0..., 2.0 is 0x4000....
  Result<Position2D> p =
      DecodePosition(Bytes({0x01, 0x3F, 0xF0, 0, 0, 0, 0, 0, 0, 0x40, 0, 0, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->x, 1.0);
  EXPECT_EQ(p->y, 2.0);
}

TEST(TraciCodec, LeaderCompoundWithAnEmptyIdIsNoLeader) {
  auto leader = [](const std::string& id) {
    auto n = static_cast<int>(id.size());
    // compound of 2: string id, double gap 25.0 (0x4039000000000000).
    return Bytes({0x0F, 0, 0, 0, 2, 0x0C, 0, 0, 0, n}) + id +
           Bytes({0x0B, 0x40, 0x39, 0, 0, 0, 0, 0, 0});
  };
  Result<std::optional<Leader>> ahead = DecodeLeader(leader("lead"));
  ASSERT_TRUE(ahead.ok()) << ahead.status().ToString();
  ASSERT_TRUE(ahead->has_value());
  EXPECT_EQ((*ahead)->id, "lead");
  EXPECT_EQ((*ahead)->gap_m, 25.0);
  Result<std::optional<Leader>> none = DecodeLeader(leader(""));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST(TraciCodec, SumoErrorsKeepSumosText) {
  Result<std::string_view> err =
      DecodeStatus(0xA4, Reply(0xA4, 0xFF, "Vehicle 'nobody' is not known", ""));
  EXPECT_EQ(err.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(err.status().message().find("nobody"), std::string::npos);
  EXPECT_EQ(DecodeStatus(0xA4, Reply(0xA4, 0x01, "", "")).status().code(),
            Status::Code::kUnimplemented);
}

TEST(TraciCodec, EveryTruncationOfAReplyIsAnError) {
  std::string body = Reply(0xA4, 0x00, "", kSpeedResponse);
  for (std::size_t n = 0; n < body.size(); ++n) {
    std::string cut = body.substr(0, n);
    Result<std::string_view> after = DecodeStatus(kCmdGetVehicleVariable, cut);
    Result<std::string_view> value =
        after.ok() ? DecodeGetValue(*after, kResponseGetVehicleVariable, kSpeed, "ego")
                   : after.status();
    Result<double> speed = value.ok() ? DecodeDouble(*value) : value.status();
    ASSERT_FALSE(speed.ok()) << n << " bytes decoded";
    EXPECT_EQ(speed.status().code(), Status::Code::kInternal) << n;
    EXPECT_NE(speed.status().message().find("malformed TraCI reply"), std::string::npos);
  }
  for (std::size_t n = 0; n < 4; ++n) EXPECT_FALSE(DecodeMessageLength(body.substr(0, n)).ok());
}

TEST(TraciCodec, MalformedRepliesAreErrors) {
  auto malformed = [](const Status& s) { return s.code() == Status::Code::kInternal; };
  // Message lengths below the prefix itself or past the cap.
  EXPECT_TRUE(malformed(DecodeMessageLength(Bytes({0, 0, 0, 3})).status()));
  EXPECT_TRUE(malformed(DecodeMessageLength(Bytes({0x7F, 0xFF, 0xFF, 0xFF})).status()));
  EXPECT_TRUE(malformed(DecodeMessageLength(Bytes({0xFF, 0xFF, 0xFF, 0xFF})).status()));
  // A status for another command; an extended length shorter than its header.
  EXPECT_TRUE(malformed(DecodeStatus(0xA4, Reply(0xC4, 0x00, "", "")).status()));
  EXPECT_TRUE(malformed(DecodeStatus(0xA4, Bytes({0, 0, 0, 0, 5, 0xA4, 0})).status()));
  // A response for another vehicle, or of the wrong type.
  EXPECT_TRUE(malformed(DecodeGetValue(kSpeedResponse, 0xB4, 0x40, "other").status()));
  EXPECT_TRUE(malformed(DecodeInt(Bytes({0x0B, 0, 0, 0, 0, 0, 0, 0, 0})).status()));
  // Lengths and counts that claim more than there is: no allocation of 2 GiB.
  EXPECT_TRUE(malformed(DecodeString(Bytes({0x0C, 0x7F, 0xFF, 0xFF, 0xFF, 'x'})).status()));
  EXPECT_TRUE(malformed(DecodeString(Bytes({0x0C, 0xFF, 0xFF, 0xFF, 0xFF})).status()));
  EXPECT_TRUE(malformed(DecodeStringList(Bytes({0x0E, 0x7F, 0xFF, 0xFF, 0xFF})).status()));
  EXPECT_TRUE(malformed(DecodeLeader(Bytes({0x0F, 0, 0, 0, 3, 0x0C, 0, 0, 0, 0, 0x0B})).status()));
}

TEST(TraciCodec, RandomGarbageNeverCrashes) {
  std::mt19937 rng(17);
  for (int i = 0; i < 2000; ++i) {
    std::string junk(rng() % 64, '\0');
    for (char& c : junk) c = static_cast<char>(rng() % 4 == 0 ? rng() : rng() % 24);
    // Only that each decoder returns; whatever it decided is fine.
    (void)DecodeMessageLength(junk);
    (void)DecodeStatus(static_cast<int>(rng() % 256), junk);
    (void)DecodeGetValue(junk, 0xB4, 0x40, "ego");
    (void)DecodeVersion(junk);
    (void)DecodeDouble(junk);
    (void)DecodeInt(junk);
    (void)DecodeString(junk);
    (void)DecodeStringList(junk);
    (void)DecodePosition(junk);
    (void)DecodeLeader(junk);
  }
}

}  // namespace
}  // namespace scadas::sim::traci
