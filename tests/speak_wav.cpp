// speak_wav OUT.wav "words" [VOICE]: the words said by espeak-ng, as a
// 16 kHz mono WAV padded like a push-to-talk recording. The browser speech
// test feeds it to Chromium's fake microphone.
#include <fstream>
#include <iostream>

#include "scadas/speech/speech_synthesizer.hpp"
#include "scadas/speech/test_audio.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: speak_wav OUT.wav \"words\" [VOICE]\n";
    return 2;
  }
  auto tts = scadas::MakeEspeakSynthesizer();
  if (!tts.ok()) {
    std::cerr << "speak_wav: " << tts.status().message() << "\n";
    return 1;
  }
  scadas::Voice voice;
  if (argc > 3) voice.name = argv[3];
  auto pcm = scadas::SpeakAt16k(**tts, argv[2], voice, 0.4);
  if (!pcm.ok()) {
    std::cerr << "speak_wav: " << pcm.status().message() << "\n";
    return 1;
  }
  std::ofstream(argv[1], std::ios::binary) << scadas::EncodeWav(*pcm);
  std::cout << pcm->seconds() << "\n";
  return 0;
}
