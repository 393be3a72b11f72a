/* Compiles the protocol header as strict C99 and exercises every function, so a C++-ism fails the build. */
#include "snnpilot/protocol/deck_uart.h"

int snn_deck_c99_roundtrip(void);
int snn_deck_c99_roundtrip(void) {
  SnnDeckCfFrame cf;
  SnnDeckCfFrame back;
  SnnDeckReplyFrame r;
  SnnDeckReplyFrame rback;
  SnnDeckParser parser;
  uint8_t wire[SNN_DECK_CF_FRAME_LEN];
  uint8_t out[SNN_DECK_MAX_FRAME_LEN];
  uint8_t reply[SNN_DECK_REPLY_FRAME_LEN];
  size_t i;
  int got = 0;
  memset(&cf, 0, sizeof(cf));
  cf.thrust = 36000.0f;
  cf.acc_z_g = 1.0f;
  snn_deck_encode_cf(&cf, wire);
  snn_deck_parser_init(&parser, SNN_DECK_CF_FRAME_LEN);
  for (i = 0; i < sizeof(wire); ++i) got += snn_deck_parser_push(&parser, wire[i], out);
  if (got != 1 || !snn_deck_decode_cf(out, sizeof(out), &back) || back.thrust != cf.thrust) return 0;
  r.torque_x = -5;
  r.torque_y = 6;
  r.torque_z = 7;
  r.integral_x = 8;
  r.integral_y = -9;
  snn_deck_encode_reply(&r, reply);
  if (!snn_deck_decode_reply(reply, sizeof(reply), &rback) || rback.integral_y != -9) return 0;
  return 1;
}
