// libFuzzer: any byte string through both parsers and decoders; ASan/UBSan catch any read past a buffer.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "snnpilot/protocol/deck_uart.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  SnnDeckParser cf, reply;
  snn_deck_parser_init(&cf, SNN_DECK_CF_FRAME_LEN);
  snn_deck_parser_init(&reply, SNN_DECK_REPLY_FRAME_LEN);
  uint8_t out[SNN_DECK_MAX_FRAME_LEN];
  for (size_t i = 0; i < size; ++i) {
    if (snn_deck_parser_push(&cf, data[i], out)) {
      SnnDeckCfFrame f;
      if (!snn_deck_decode_cf(out, SNN_DECK_CF_FRAME_LEN, &f))
        std::abort();  // the parser only emits valid frames
    }
    if (snn_deck_parser_push(&reply, data[i], out)) {
      SnnDeckReplyFrame f;
      if (!snn_deck_decode_reply(out, SNN_DECK_REPLY_FRAME_LEN, &f)) std::abort();
    }
    if (cf.len >= SNN_DECK_CF_FRAME_LEN || reply.len >= SNN_DECK_REPLY_FRAME_LEN) std::abort();
  }
  SnnDeckCfFrame f;
  snn_deck_decode_cf(data, size, &f);
  SnnDeckReplyFrame r;
  snn_deck_decode_reply(data, size, &r);
  return 0;
}
