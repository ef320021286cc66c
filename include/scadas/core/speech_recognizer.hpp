// SpeechRecognizer: the seam between the microphone and the agent.
//
// The agent reads words; where they came from is this interface's business.
// The on-board implementation is PocketSphinx over a domain language model
// (speech/, MakePocketSphinxRecognizer); a better engine is another
// implementation, with nothing in the agent to change.
#pragma once

#include <string>

#include "scadas/core/audio.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct Transcript {
  std::string text;  // lower case words, "" when nothing was heard
  // How sure the recogniser is of the words, 0..1: the lowest posterior of
  // any word (one unsure word makes an unsure sentence). A decision ("yes")
  // heard below AgentOptions::min_decision_confidence is asked back.
  double confidence = 0;
  double audio_s = 0;    // length of the audio
  double decode_ms = 0;  // whole utterance, from the first sample to the transcript
  // From the end of speech to the transcript: the driver's wait. A recogniser
  // that hears the utterance whole (push-to-talk released) waits for all of
  // decode_ms; one that decodes as the audio arrives, only for its tail.
  double tail_ms = 0;
  std::string model;  // which model produced the words: "domain" or "generic"
};

class SpeechRecognizer {
 public:
  virtual ~SpeechRecognizer() = default;
  // One utterance at kSpeechRate. Not thread-safe: one utterance at a time.
  virtual Result<Transcript> Recognize(const Pcm& audio) = 0;
};

}  // namespace scadas
