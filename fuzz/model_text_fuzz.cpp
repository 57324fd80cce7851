// Model file parser on text in memory; a model it accepts must write back to
// text that reads back to the same text (the format's exact round trip).
// Rejections are core::ModelFormatError only.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/fnn_model_text.hpp"

using cncfnn::core::ModelFormatError;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const cncfnn::core::FnnModel m = cncfnn::core::model_from_text(text, "fuzz.fnn");
    const std::string once = cncfnn::core::model_to_text(m);
    if (cncfnn::core::model_to_text(cncfnn::core::model_from_text(once, "rewritten.fnn")) != once) std::abort();
  } catch (const ModelFormatError&) {
    // expected: the parser's one error type
  }
  return 0;
}
