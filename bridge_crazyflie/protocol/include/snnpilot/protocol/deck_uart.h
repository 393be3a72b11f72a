/*
 * The UART link between a Crazyflie and the SNN deck (Teensy 4.0), docs/method.md §5.
 *
 * Dependency-free C99 (also valid C++): usable on the host, on the Teensy and in a Crazyflie app.
 * No heap, no I/O; the parser never reads or writes past its own buffer.
 *
 * On the wire every frame is the start byte 0x9A followed by a packed little-endian struct whose last
 * byte is a checksum: the sum of the struct's preceding bytes mod 256 (the start byte is not summed).
 *
 *   Crazyflie -> deck, 42 bytes on the wire (41-byte struct):
 *     float32 thrust, roll_deg, pitch_deg, yaw_rate_dps, gyro_x_dps, gyro_y_dps, gyro_z_dps,
 *             acc_x_g, acc_y_g, acc_z_g; uint8 checksum
 *   deck -> Crazyflie, 12 bytes on the wire (11-byte struct):
 *     int16 torque_x, torque_y, torque_z, integral_x, integral_y; uint8 checksum
 */
#ifndef SNNPILOT_PROTOCOL_DECK_UART_H
#define SNNPILOT_PROTOCOL_DECK_UART_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SNN_DECK_START_BYTE 0x9A
#define SNN_DECK_BAUD 460800
#define SNN_DECK_CF_STRUCT_LEN 41   /* 10 floats + checksum */
#define SNN_DECK_CF_FRAME_LEN 42    /* + start byte */
#define SNN_DECK_REPLY_STRUCT_LEN 11 /* 5 int16 + checksum */
#define SNN_DECK_REPLY_FRAME_LEN 12
#define SNN_DECK_MAX_FRAME_LEN SNN_DECK_CF_FRAME_LEN

/* What the Crazyflie sends every 2 ms. */
typedef struct {
  float thrust;        /* motor command units, 0..65535; 0 resets the network on the deck */
  float roll_deg;      /* attitude setpoint */
  float pitch_deg;
  float yaw_rate_dps;
  float gyro_x_dps;    /* filtered IMU, Crazyflie log units */
  float gyro_y_dps;
  float gyro_z_dps;
  float acc_x_g;
  float acc_y_g;
  float acc_z_g;
} SnnDeckCfFrame;

/* What the deck answers: torques and integral terms in int16 mixer units. The Crazyflie uses
 * torque + integral x I-gain as its command. */
typedef struct {
  int16_t torque_x;
  int16_t torque_y;
  int16_t torque_z;
  int16_t integral_x;
  int16_t integral_y;
} SnnDeckReplyFrame;

static inline uint8_t snn_deck_checksum(const uint8_t* bytes, size_t n) {
  uint8_t sum = 0;
  size_t i;
  for (i = 0; i < n; ++i) sum = (uint8_t)(sum + bytes[i]);
  return sum;
}

/* Little-endian field codecs (independent of the host's byte order). */
static inline void snn_deck_put_f32(uint8_t* p, float v) {
  uint32_t u;
  memcpy(&u, &v, 4);
  p[0] = (uint8_t)u;
  p[1] = (uint8_t)(u >> 8);
  p[2] = (uint8_t)(u >> 16);
  p[3] = (uint8_t)(u >> 24);
}
static inline float snn_deck_get_f32(const uint8_t* p) {
  const uint32_t u = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
  float v;
  memcpy(&v, &u, 4);
  return v;
}
static inline void snn_deck_put_i16(uint8_t* p, int16_t v) {
  const uint16_t u = (uint16_t)v;
  p[0] = (uint8_t)u;
  p[1] = (uint8_t)(u >> 8);
}
static inline int16_t snn_deck_get_i16(const uint8_t* p) {
  return (int16_t)(uint16_t)((uint16_t)p[0] | ((uint16_t)p[1] << 8));
}

/* Encoders write a whole wire frame (start byte included) and return its length. */
static inline size_t snn_deck_encode_cf(const SnnDeckCfFrame* f, uint8_t out[SNN_DECK_CF_FRAME_LEN]) {
  const float v[10] = {f->thrust,     f->roll_deg,   f->pitch_deg,  f->yaw_rate_dps, f->gyro_x_dps,
                       f->gyro_y_dps, f->gyro_z_dps, f->acc_x_g,    f->acc_y_g,      f->acc_z_g};
  size_t i;
  out[0] = SNN_DECK_START_BYTE;
  for (i = 0; i < 10; ++i) snn_deck_put_f32(out + 1 + 4 * i, v[i]);
  out[SNN_DECK_CF_FRAME_LEN - 1] = snn_deck_checksum(out + 1, SNN_DECK_CF_STRUCT_LEN - 1);
  return SNN_DECK_CF_FRAME_LEN;
}

static inline size_t snn_deck_encode_reply(const SnnDeckReplyFrame* f, uint8_t out[SNN_DECK_REPLY_FRAME_LEN]) {
  out[0] = SNN_DECK_START_BYTE;
  snn_deck_put_i16(out + 1, f->torque_x);
  snn_deck_put_i16(out + 3, f->torque_y);
  snn_deck_put_i16(out + 5, f->torque_z);
  snn_deck_put_i16(out + 7, f->integral_x);
  snn_deck_put_i16(out + 9, f->integral_y);
  out[SNN_DECK_REPLY_FRAME_LEN - 1] = snn_deck_checksum(out + 1, SNN_DECK_REPLY_STRUCT_LEN - 1);
  return SNN_DECK_REPLY_FRAME_LEN;
}

/* Decoders take a whole wire frame; they return 1 when the start byte and checksum are right, else 0
 * (and leave *f untouched). */
static inline int snn_deck_decode_cf(const uint8_t* in, size_t n, SnnDeckCfFrame* f) {
  float v[10];
  size_t i;
  if (n < SNN_DECK_CF_FRAME_LEN || in[0] != SNN_DECK_START_BYTE) return 0;
  if (snn_deck_checksum(in + 1, SNN_DECK_CF_STRUCT_LEN - 1) != in[SNN_DECK_CF_FRAME_LEN - 1]) return 0;
  for (i = 0; i < 10; ++i) v[i] = snn_deck_get_f32(in + 1 + 4 * i);
  f->thrust = v[0];
  f->roll_deg = v[1];
  f->pitch_deg = v[2];
  f->yaw_rate_dps = v[3];
  f->gyro_x_dps = v[4];
  f->gyro_y_dps = v[5];
  f->gyro_z_dps = v[6];
  f->acc_x_g = v[7];
  f->acc_y_g = v[8];
  f->acc_z_g = v[9];
  return 1;
}

static inline int snn_deck_decode_reply(const uint8_t* in, size_t n, SnnDeckReplyFrame* f) {
  if (n < SNN_DECK_REPLY_FRAME_LEN || in[0] != SNN_DECK_START_BYTE) return 0;
  if (snn_deck_checksum(in + 1, SNN_DECK_REPLY_STRUCT_LEN - 1) != in[SNN_DECK_REPLY_FRAME_LEN - 1]) return 0;
  f->torque_x = snn_deck_get_i16(in + 1);
  f->torque_y = snn_deck_get_i16(in + 3);
  f->torque_z = snn_deck_get_i16(in + 5);
  f->integral_x = snn_deck_get_i16(in + 7);
  f->integral_y = snn_deck_get_i16(in + 9);
  return 1;
}

/* A streaming parser for one direction: feed it bytes as they come; it returns a frame each time one is
 * complete and valid. After a bad checksum it rescans the bytes it already holds for the next start byte,
 * so a frame that follows garbage or a truncated frame is not lost. State lives in the struct (no
 * statics): one per link. */
typedef struct {
  uint8_t buf[SNN_DECK_MAX_FRAME_LEN];
  size_t len;         /* bytes held, buf[0] is a start byte when len > 0 */
  size_t frame_len;   /* SNN_DECK_CF_FRAME_LEN or SNN_DECK_REPLY_FRAME_LEN */
  uint32_t frames_ok;
  uint32_t bad_checksum; /* candidate frames whose checksum failed */
  uint32_t skipped_bytes; /* bytes dropped while looking for a start byte */
} SnnDeckParser;

static inline void snn_deck_parser_init(SnnDeckParser* p, size_t frame_len) {
  memset(p, 0, sizeof(*p));
  p->frame_len = (frame_len == SNN_DECK_REPLY_FRAME_LEN) ? SNN_DECK_REPLY_FRAME_LEN : SNN_DECK_CF_FRAME_LEN;
}

/* Drops buf[0] (a false start) and keeps what follows from the next start byte on. */
static inline void snn_deck_parser_resync(SnnDeckParser* p) {
  size_t i;
  for (i = 1; i < p->len; ++i) {
    if (p->buf[i] == SNN_DECK_START_BYTE) break;
  }
  p->skipped_bytes += (uint32_t)i;
  memmove(p->buf, p->buf + i, p->len - i);
  p->len -= i;
}

/* Feeds one byte. Returns 1 when `frame_out` (frame_len bytes, start byte first) now holds a valid frame. */
static inline int snn_deck_parser_push(SnnDeckParser* p, uint8_t byte, uint8_t* frame_out) {
  if (p->len == 0 && byte != SNN_DECK_START_BYTE) {
    p->skipped_bytes++;
    return 0;
  }
  p->buf[p->len++] = byte;
  if (p->len < p->frame_len) return 0;
  if (snn_deck_checksum(p->buf + 1, p->frame_len - 2) == p->buf[p->frame_len - 1]) {
    memcpy(frame_out, p->buf, p->frame_len);
    p->frames_ok++;
    p->len = 0;
    return 1;
  }
  p->bad_checksum++;
  snn_deck_parser_resync(p);
  /* What is left is shorter than a frame and starts with a start byte (or is empty). */
  return 0;
}

#ifdef __cplusplus
}
#endif

#endif /* SNNPILOT_PROTOCOL_DECK_UART_H */
