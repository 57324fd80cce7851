#pragma once
// The model file format, as pure text conversion (the file I/O, atomic write
// included, lives in config/model_store.hpp). Human-readable and versioned:
//
//   cncfnn-model 2
//   shape <inputs> <terms> <outputs> <tnorm> <membership>
//                                    membership: one kind per input, comma
//                                    separated, inputs in order, each gaussian
//                                    or fnn5: "shape 2 7 1 min gaussian,fnn5"
//   wa <n values>
//   centre <i> <T values>            one line per input
//   sigma <i> <T values>             one line per input
//   w23 <r> <N values>               FNN5 inputs' terms only, N = kFnn5Components;
//                                    r = FnnShape::fnn5_row(i, j): FNN5 inputs
//                                    before i times T, plus j (fnn_params.hpp)
//   fnn5_anchor <r> <x_lo> <x_hi>    optional, FNN5 only: one line per w23 row,
//                                    all rows or none; the eq. (22) anchors of
//                                    term r as (x - centre) / sigma, each in
//                                    [-2, 2] (FnnParams::fnn5_anchor). Absent:
//                                    located when the model is loaded, which can
//                                    pick another extremum than the running
//                                    network had (docs/lee-teng.md)
//   wf <m values>
//   we <k> <S values>                one line per output
//   we_initial <k> <S values>        one line per output
//   learner <phase> <cost_filtered> <updates> [<fnn5_next_term>]
//                                    the last only with FNN5 inputs, optional:
//                                    the term the next EBP update re-locates
//                                    (LearnerState::fnn5_next_term; absent: 0)
//   covariance <k> <row> <S values>  S lines per output (absent: Q_0)
//   crc32 <8 hex digits>             CRC-32 (IEEE) of every byte before this line
//
// Version 1 (still read, no longer written) is the same except that the shape
// line carries one membership word for every input ("... min fnn5"); with
// every input FNN5 its w23 rows are the same as version 2's.
//
// The anchor lines and the learner's fnn5_next_term came after version 2 was
// first written, without a version bump: both are optional, a version-2 file
// without them reads as before, Gaussian models' files are unchanged, and no
// version-2 file had left the project then (the only reader that rejects them
// is a development build of the same day).
//
// Doubles are written with 17 significant digits, so a round trip is exact.
// Parsing checks everything and reports "SOURCE:LINE: problem" (never any
// other exception): every value finite (subnormal ones are numbers), widths
// > 0, the learner's cost_filtered >= 0.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/fnn_model.hpp"

namespace cncfnn::core {

/// Written by model_to_text(); model_from_text() reads versions 1 to this.
inline constexpr int kModelFormatVersion = 2;

/// A model text that cannot be read; what() names the source and line.
class ModelFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[nodiscard]] std::string model_to_text(const FnnModel& model);
/// Throws ModelFormatError. `source` names the file in messages.
[[nodiscard]] FnnModel model_from_text(std::string_view text, std::string_view source);

/// CRC-32 (IEEE 802.3, reflected, init and xorout 0xFFFFFFFF).
[[nodiscard]] std::uint32_t crc32(std::string_view bytes) noexcept;

}  // namespace cncfnn::core
