// The deck's UART frames: byte layout, round trips, and a streaming parser that resynchronises.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "snnpilot/protocol/deck_uart.h"

extern "C" int snn_deck_c99_roundtrip(void);

namespace {

SnnDeckCfFrame random_cf(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-500.f, 500.f);
  return {std::abs(u(rng)) * 100, u(rng),       u(rng),      u(rng), u(rng), u(rng), u(rng),
          u(rng) / 100,           u(rng) / 100, u(rng) / 100};
}

bool same(const SnnDeckCfFrame& a, const SnnDeckCfFrame& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

}  // namespace

TEST(Protocol, HeaderIsPlainC99) {
  EXPECT_EQ(snn_deck_c99_roundtrip(), 1);
}

TEST(Protocol, FrameSizesMatchTheDeck) {
  EXPECT_EQ(SNN_DECK_CF_STRUCT_LEN, 41);
  EXPECT_EQ(SNN_DECK_REPLY_STRUCT_LEN, 11);
  EXPECT_EQ(SNN_DECK_BAUD, 460800);
}

TEST(Protocol, ReplyBytesAreLittleEndianWithByteSum) {
  // GIVEN torque_x = 0x0102, torque_y = -1, the rest 0
  SnnDeckReplyFrame r{0x0102, -1, 0, 0, 0};
  uint8_t w[SNN_DECK_REPLY_FRAME_LEN];
  ASSERT_EQ(snn_deck_encode_reply(&r, w), 12u);
  // THEN the wire is 9A 02 01 FF FF 00.. and the checksum is (2 + 1 + 255 + 255) mod 256 = 1
  const uint8_t expect[12] = {0x9A, 0x02, 0x01, 0xFF, 0xFF, 0, 0, 0, 0, 0, 0, 0x01};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(w[i], expect[i]) << "byte " << i;
}

TEST(Protocol, CfBytesAreLittleEndianFloats) {
  SnnDeckCfFrame f{};
  f.thrust = 1.0f;  // 0x3F800000
  uint8_t w[SNN_DECK_CF_FRAME_LEN];
  snn_deck_encode_cf(&f, w);
  EXPECT_EQ(w[0], 0x9A);
  EXPECT_EQ(w[1], 0x00);
  EXPECT_EQ(w[3], 0x80);
  EXPECT_EQ(w[4], 0x3F);
  EXPECT_EQ(w[41], static_cast<uint8_t>(0x80 + 0x3F));
}

TEST(Protocol, RoundTripsAndRejectsBadFrames) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const auto f = random_cf(rng);
    uint8_t w[SNN_DECK_CF_FRAME_LEN];
    snn_deck_encode_cf(&f, w);
    SnnDeckCfFrame back{};
    ASSERT_TRUE(snn_deck_decode_cf(w, sizeof(w), &back));
    ASSERT_TRUE(same(f, back));
    // a flipped payload bit, a wrong start byte and a short buffer are refused
    uint8_t bad[SNN_DECK_CF_FRAME_LEN];
    std::memcpy(bad, w, sizeof(w));
    bad[1 + rng() % 40] ^= static_cast<uint8_t>(1u << (rng() % 8));
    EXPECT_FALSE(snn_deck_decode_cf(bad, sizeof(bad), &back));
    std::memcpy(bad, w, sizeof(w));
    bad[0] = 0x9B;
    EXPECT_FALSE(snn_deck_decode_cf(bad, sizeof(bad), &back));
    EXPECT_FALSE(snn_deck_decode_cf(w, sizeof(w) - 1, &back));
  }
  SnnDeckReplyFrame r{-32768, 32767, 5, -6, 7}, rb{};
  uint8_t w[SNN_DECK_REPLY_FRAME_LEN];
  snn_deck_encode_reply(&r, w);
  ASSERT_TRUE(snn_deck_decode_reply(w, sizeof(w), &rb));
  EXPECT_EQ(std::memcmp(&r, &rb, sizeof(r)), 0);
}

TEST(Protocol, BackToBackFramesAllParse) {
  std::mt19937 rng(4);
  SnnDeckParser p;
  snn_deck_parser_init(&p, SNN_DECK_CF_FRAME_LEN);
  uint8_t out[SNN_DECK_MAX_FRAME_LEN];
  int got = 0;
  for (int i = 0; i < 10000; ++i) {
    const auto f = random_cf(rng);
    uint8_t w[SNN_DECK_CF_FRAME_LEN];
    snn_deck_encode_cf(&f, w);
    for (uint8_t b : w) {
      if (snn_deck_parser_push(&p, b, out)) {
        SnnDeckCfFrame back{};
        ASSERT_TRUE(snn_deck_decode_cf(out, SNN_DECK_CF_FRAME_LEN, &back));
        ASSERT_TRUE(same(f, back)) << "frame " << i;
        ++got;
      }
    }
  }
  EXPECT_EQ(got, 10000);
  EXPECT_EQ(p.bad_checksum, 0u);
  EXPECT_EQ(p.skipped_bytes, 0u);
}

// A stream of valid frames mixed with random garbage (start bytes included), truncated frames and
// frames with a corrupted byte. The parser must recover the valid frames in order, never emit one that
// was not sent, and never hold more than one frame.
void run_mixed_stream(std::size_t frame_len, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> stream;
  std::vector<std::vector<uint8_t>> sent;
  while (stream.size() < 2'000'000) {
    std::vector<uint8_t> w(frame_len);
    if (frame_len == SNN_DECK_CF_FRAME_LEN) {
      const auto f = random_cf(rng);
      snn_deck_encode_cf(&f, w.data());
    } else {
      SnnDeckReplyFrame r{static_cast<int16_t>(rng()), static_cast<int16_t>(rng()),
                          static_cast<int16_t>(rng()), static_cast<int16_t>(rng()),
                          static_cast<int16_t>(rng())};
      snn_deck_encode_reply(&r, w.data());
    }
    switch (rng() % 6) {
      case 0: {  // garbage, with start bytes in it
        const int n = 1 + rng() % 60;
        for (int i = 0; i < n; ++i) stream.push_back(rng() % 8 == 0 ? SNN_DECK_START_BYTE : rng() & 0xFF);
        break;
      }
      case 1:  // truncated frame
        stream.insert(stream.end(), w.begin(), w.begin() + 1 + rng() % (frame_len - 1));
        break;
      case 2: {  // corrupted frame
        w[1 + rng() % (frame_len - 1)] ^= static_cast<uint8_t>(1 + rng() % 255);
        stream.insert(stream.end(), w.begin(), w.end());
        break;
      }
      default:
        sent.push_back(w);
        stream.insert(stream.end(), w.begin(), w.end());
    }
  }
  SnnDeckParser p;
  snn_deck_parser_init(&p, frame_len);
  uint8_t out[SNN_DECK_MAX_FRAME_LEN];
  std::size_t next = 0, matched = 0, spurious = 0;
  for (uint8_t b : stream) {
    ASSERT_LT(p.len, frame_len);
    if (!snn_deck_parser_push(&p, b, out)) continue;
    // Valid frames come out in order; look ahead a little for the one we got.
    bool found = false;
    for (std::size_t k = next; k < std::min(sent.size(), next + 4); ++k) {
      if (std::equal(sent[k].begin(), sent[k].end(), out)) {
        next = k + 1;
        ++matched;
        found = true;
        break;
      }
    }
    // A garbage run can pass the 8-bit checksum by chance (1 in 256 candidates): counted, rare.
    if (!found) ++spurious;
  }
  const double recovered = static_cast<double>(matched) / static_cast<double>(sent.size());
  EXPECT_GT(recovered, 0.99) << matched << " of " << sent.size();
  EXPECT_LT(static_cast<double>(spurious), 0.01 * static_cast<double>(sent.size()));
  EXPECT_GT(p.bad_checksum, 0u);
  EXPECT_GT(p.skipped_bytes, 0u);
  EXPECT_EQ(p.frames_ok, matched + spurious);
}

TEST(Protocol, ParserResynchronisesOnMillionsOfMixedBytesCf) {
  run_mixed_stream(SNN_DECK_CF_FRAME_LEN, 11);
}
TEST(Protocol, ParserResynchronisesOnMillionsOfMixedBytesReply) {
  run_mixed_stream(SNN_DECK_REPLY_FRAME_LEN, 12);
}
