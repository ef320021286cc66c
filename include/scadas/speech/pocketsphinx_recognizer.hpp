// The on-board recogniser: PocketSphinx (Debian's pocketsphinx with the
// pocketsphinx-en-us acoustic model), listening first for the sentences this
// assistant is for and falling back to the generic English model.
//
// The domain model is built with the binary (speech/tools/make_domain_lm.cpp:
// the refiner's training corpus and every speed it reads, spoken). A
// transcript the domain model is unsure of is decoded again with Debian's
// generic model, and the surer of the two is kept: what the driver said
// outside the domain is not forced into domain words ("set speed fifty").
#pragma once

#include <memory>
#include <string>

#include "scadas/core/speech_recognizer.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct PocketSphinxOptions {
  // "" = the paths found when the binary was built (or $SCADAS_SPEECH_DIR for
  // the domain files, $SCADAS_SPEECH_HMM for the acoustic model).
  std::string acoustic_model;
  std::string domain_lm;
  std::string domain_dict;
  std::string generic_lm;
  std::string generic_dict;
  // Domain confidence below this: the generic model decodes too (lazily
  // loaded, about a second the first time). 0 never falls back.
  double fallback_below = 0.01;
  // The generic model's transcript is kept only this sure (and surer than
  // the domain's).
  double generic_at_least = 0.3;
};

// kNotFound naming the missing model file; kInternal when PocketSphinx
// refuses the configuration.
Result<std::unique_ptr<SpeechRecognizer>> MakePocketSphinxRecognizer(
    const PocketSphinxOptions& options = {});

}  // namespace scadas
