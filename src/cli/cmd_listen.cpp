// scadas listen FILE.wav... : what the on-board recogniser hears in each file.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"

namespace scadas::cli {
namespace {

struct ListenOptions {
  std::vector<std::string> files;
};

std::string Ms(double ms) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f ms", ms);
  return b;
}

int RunListen(const GlobalOptions& g, const ListenOptions& o) {
  // Every file is read and checked before any is heard: a bad one in the
  // list is one error line and nothing else.
  std::vector<Pcm> audio;
  for (const std::string& f : o.files) {
    Result<Pcm> pcm = ReadWav(f);
    if (!pcm.ok()) return Fail(pcm.status().message());
    audio.push_back(std::move(*pcm));
  }
  Result<std::unique_ptr<SpeechRecognizer>> rec = MakePocketSphinxRecognizer();
  if (!rec.ok()) return Fail(rec.status().message());
  for (size_t i = 0; i < o.files.size(); ++i) {
    Result<Transcript> t = (*rec)->Recognize(audio[i]);
    if (!t.ok()) return Fail(o.files[i] + ": " + t.status().message());
    if (g.json) {
      nlohmann::json j = {
          {"file", o.files[i]},    {"text", t->text},           {"confidence", t->confidence},
          {"audio_s", t->audio_s}, {"decode_ms", t->decode_ms}, {"tail_ms", t->tail_ms},
          {"model", t->model}};
      std::cout << j.dump() << "\n";
    } else {
      char conf[16];
      std::snprintf(conf, sizeof conf, "%.2f", t->confidence);
      std::cout << o.files[i] << ": \"" << t->text << "\" (confidence " << conf << ", " << t->model
                << " model; " << Ms(t->audio_s * 1000) << " of audio, transcript " << Ms(t->tail_ms)
                << " after the end of speech, " << Ms(t->decode_ms) << " decoding in all)\n";
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterListen(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<ListenOptions>();
  CLI::App* sub = app.add_subcommand(
      "listen",
      "Recognise speech on board (PocketSphinx, the domain model first): each file's transcript "
      "with its confidence and timing");
  sub->add_option("files", opts->files, std::string("Audio files: ") + kExpectedWav)->required();
  *run = [&g, opts] { return RunListen(g, *opts); };
}

}  // namespace scadas::cli
