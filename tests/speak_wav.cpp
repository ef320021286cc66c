// speak_wav OUT.wav "words" [VOICE [PAD_S]]: the words said by espeak-ng, as
// a 16 kHz mono WAV with PAD_S (default 0.4) of silence either side. The
// browser speech test feeds it to Chromium's fake microphone, with a long
// lead so the page's capture has started before the words do.
#include <fstream>
#include <iostream>
#include <string>

#include "scadas/speech/speech_synthesizer.hpp"
#include "scadas/speech/test_audio.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: speak_wav OUT.wav \"words\" [VOICE [PAD_S]]\n";
    return 2;
  }
  auto tts = scadas::MakeEspeakSynthesizer();
  if (!tts.ok()) {
    std::cerr << "speak_wav: " << tts.status().message() << "\n";
    return 1;
  }
  scadas::Voice voice;
  if (argc > 3) voice.name = argv[3];
  auto pcm = scadas::SpeakAt16k(**tts, argv[2], voice, argc > 4 ? std::stod(argv[4]) : 0.4);
  if (!pcm.ok()) {
    std::cerr << "speak_wav: " << pcm.status().message() << "\n";
    return 1;
  }
  std::ofstream(argv[1], std::ios::binary) << scadas::EncodeWav(*pcm);
  std::cout << pcm->seconds() << "\n";
  return 0;
}
