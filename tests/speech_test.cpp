// The voice on board: WAV files read or refused by name, the spoken form the
// language model and the evaluation share, real recognition of espeak-ng's
// speech read by the refiner, the ask-back of an unsure "yes" (never
// applied), spoken replay lines and `scadas listen`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/agent/session_runner.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"
#include "scadas/speech/speech_synthesizer.hpp"
#include "scadas/speech/spoken_form.hpp"
#include "scadas/speech/test_audio.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::TempDir;

// The one synthesiser and recogniser of the suite (loading takes a moment).
SpeechSynthesizer& Tts() {
  static std::unique_ptr<SpeechSynthesizer> t = [] {
    auto r = MakeEspeakSynthesizer();
    return r.ok() ? std::move(*r) : nullptr;
  }();
  return *t;
}
SpeechRecognizer& Ears() {
  static std::unique_ptr<SpeechRecognizer> r = [] {
    auto m = MakePocketSphinxRecognizer();
    return m.ok() ? std::move(*m) : nullptr;
  }();
  return *r;
}

Pcm Say(const std::string& words) {
  Result<Pcm> p = SpeakAt16k(Tts(), words, Voice{"en-us", 170, 50});
  EXPECT_TRUE(p.ok()) << p.status().message();
  return p.ok() ? *p : Pcm{};
}

std::string WavHeader(int channels, int bits, int rate) {
  Pcm one;
  one.sample_rate = rate;
  one.samples = {0, 1000, -1000, 0};
  std::string w = EncodeWav(one);
  w[22] = static_cast<char>(channels);
  w[34] = static_cast<char>(bits);
  return w;
}

TEST(Wav, UnsupportedFilesAreRefusedNamingTheFileAndTheFormat) {
  std::string alaw = WavHeader(1, 8, 8000);
  alaw[20] = 6;  // G.711 A-law: compressed
  for (const auto& [bytes, why] :
       std::vector<std::pair<std::string, std::string>>{{WavHeader(1, 12, 16000), "12-bit samples"},
                                                        {WavHeader(0, 16, 16000), "0 channels"},
                                                        {alaw, "compressed (format 6)"},
                                                        {"ID3\x03 an mp3 file", "not a WAV file"},
                                                        {"just some text", "not a WAV file"}}) {
    Result<Pcm> r = ParseWav(bytes, "turn.wav");
    ASSERT_FALSE(r.ok()) << why;
    EXPECT_EQ(r.status().message().rfind("turn.wav: ", 0), 0u) << r.status().message();
    EXPECT_NE(r.status().message().find(why), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(std::string("(expected ") + kExpectedWav + ")"),
              std::string::npos);
  }
}

// A phone's or a recorder's file (44.1 kHz stereo 24-bit, 48 kHz float) is
// heard as the same words as the 16 kHz mono one.
TEST(Wav, RecordersFormatsAreMixedToMonoAndHeardTheSame) {
  TempDir dir;
  const std::string mono = dir.file("mono.wav");
  std::ofstream(mono, std::ios::binary) << EncodeWav(Say("set the speed to sixty"));
  const std::vector<std::vector<std::string>> formats = {
      {"-r", "44100", "-c", "2", "-b", "24", "-e", "signed-integer"},
      {"-r", "48000", "-c", "1", "-b", "32", "-e", "floating-point"},
      {"-r", "22050", "-c", "2", "-b", "8", "-e", "unsigned-integer"}};
  for (const std::vector<std::string>& f : formats) {
    std::string out = dir.file("other.wav"), cmd = "sox " + mono;
    for (const std::string& a : f) cmd += " " + a;
    ASSERT_EQ(std::system((cmd + " " + out).c_str()), 0) << cmd;
    Result<Pcm> pcm = ReadWav(out);
    ASSERT_TRUE(pcm.ok()) << pcm.status().message();
    EXPECT_EQ(pcm->sample_rate, kSpeechRate);
    Result<Transcript> t = Ears().Recognize(*pcm);
    ASSERT_TRUE(t.ok());
    EXPECT_EQ(t->text, "set the speed to sixty") << cmd;
  }
  // And a quiet one (a far microphone, 26 dB down) too.
  Result<Pcm> quiet = ReadWav(mono);
  ASSERT_TRUE(quiet.ok());
  for (int16_t& v : quiet->samples) v = static_cast<int16_t>(v / 20);
  Result<Transcript> t = Ears().Recognize(*quiet);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->text, "set the speed to sixty");
}

TEST(Wav, OtherRatesAreResampledToSixteenKilohertz) {
  // One second of 440 Hz at 44.1 kHz: still one second and 440 Hz at 16 kHz.
  Pcm tone;
  tone.sample_rate = 44100;
  for (int i = 0; i < 44100; ++i)
    tone.samples.push_back(static_cast<int16_t>(8000 * std::sin(2 * M_PI * 440 * i / 44100.0)));
  Result<Pcm> back = ParseWav(EncodeWav(tone), "tone.wav");
  ASSERT_TRUE(back.ok());
  Pcm r = Resample(*back, kSpeechRate);
  EXPECT_EQ(r.sample_rate, kSpeechRate);
  EXPECT_NEAR(r.seconds(), 1.0, 0.01);
  int crossings = 0;
  for (size_t i = 1; i < r.samples.size(); ++i)
    crossings += (r.samples[i - 1] < 0) != (r.samples[i] < 0);
  EXPECT_NEAR(crossings / 2.0, 440, 3);
}

TEST(SpokenForm, DigitsAndUnitsAreWrittenAsTheyAreSaid) {
  EXPECT_EQ(SpokenForm("Set it to 55 mph!"), "set it to fifty five m p h");
  EXPECT_EQ(SpokenForm("can I go 130 km/h?"), "can i go one hundred thirty kilometres per hour");
  EXPECT_EQ(SpokenForm("what's the gap, forty-five?"), "what's the gap forty five");
  EXPECT_EQ(WordErrors(SplitWords("set the speed to fifty"), SplitWords("set speed to sixty")), 2);
}

// What espeak-ng says, heard on board and read by the refiner as the agent would.
TEST(Recognizer, SpokenRequestsAreHeardAndUnderstood) {
  struct Case {
    const char* words;
    const char* pending;
    Intent intent;
  };
  const Case cases[] = {
      {"set the speed to sixty", nullptr, Intent::kSetSpeed},
      {"turn on lane keeping", nullptr, Intent::kSetLaneKeeping},
      {"no make it forty", "set_speed", Intent::kModify},
      {"yes", "set_speed", Intent::kConfirm},
  };
  std::unique_ptr<Refiner> refiner = MakeLocalRefiner();
  for (const Case& c : cases) {
    Result<Transcript> t = Ears().Recognize(Say(c.words));
    ASSERT_TRUE(t.ok()) << t.status().message();
    EXPECT_EQ(t->text, c.words);
    EXPECT_GT(t->confidence, 0.0);
    EXPECT_LE(t->confidence, 1.0);
    EXPECT_GT(t->audio_s, 0.5);
    RefinerContext ctx;
    if (c.pending) ctx.pending_function = c.pending;
    Result<RefinedQuery> q = refiner->Refine(t->text, ctx);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(q->metadata.intent, c.intent) << t->text;
  }
}

TEST(Recognizer, AudioAtTheWrongRateIsRefused) {
  Pcm p;
  p.sample_rate = 8000;
  p.samples.assign(8000, 0);
  EXPECT_FALSE(Ears().Recognize(p).ok());
}

// The agent's side: an unsure "yes" is asked back and changes nothing; a
// sure one applies the proposal.
TEST(HeardDecision, AnUnsureYesIsAskedBackAndNeverApplied) {
  VirtualVehicle car(testing::DowntownTelemetry());
  Agent agent(MakeLocalModules(), &car, nullptr);
  TurnInput ask{"set the speed to 40", testing::RainScene(), std::nullopt};
  ask.heard_confidence = 0.9;
  ASSERT_TRUE(agent.RunTurn(ask).proposal);
  TurnInput unsure{"yes", testing::RainScene(), std::nullopt};
  unsure.heard_confidence = 0.2;
  TurnTrace t = agent.RunTurn(unsure);
  EXPECT_EQ(t.response.rfind("Did you say \"yes\"?", 0), 0u) << t.response;
  EXPECT_FALSE(t.command);
  EXPECT_EQ(car.ReadTelemetry()->set_speed_mph, 42);
  ASSERT_NE(agent.pending(), nullptr);  // still waiting for a clear answer
  TurnInput sure = unsure;
  sure.heard_confidence = 0.9;
  TurnTrace applied = agent.RunTurn(sure);
  ASSERT_TRUE(applied.command);
  EXPECT_TRUE(applied.command->ok);
  EXPECT_EQ(car.ReadTelemetry()->set_speed_mph, 40);
  // Typed words carry no confidence and are decisions as they stand.
  EXPECT_FALSE(agent.RunTurn(TurnInput{"what is my set speed", std::nullopt, std::nullopt})
                   .heard_confidence);
}

TEST(HeardDecision, AnUnsureRequestIsAskedBackNotProposed) {
  VirtualVehicle car(testing::DowntownTelemetry());
  Agent agent(MakeLocalModules(), &car, nullptr);
  // "forty five" heard as "forty nine" at 0.02: read back as asked, nothing offered.
  TurnInput unsure{"set the speed to forty nine", testing::RainScene(), std::nullopt};
  unsure.heard_confidence = 0.02;
  TurnTrace t = agent.RunTurn(unsure);
  EXPECT_EQ(t.response.rfind("Did you say \"set the speed to forty nine\"?", 0), 0u) << t.response;
  EXPECT_FALSE(t.proposal);
  EXPECT_EQ(agent.pending(), nullptr);
  // A "yes" now has nothing to apply.
  TurnInput yes{"yes", testing::RainScene(), std::nullopt};
  yes.heard_confidence = 0.95;
  EXPECT_FALSE(agent.RunTurn(yes).command);
  EXPECT_EQ(car.ReadTelemetry()->set_speed_mph, 42);
  // Heard surely, the same words are a proposal; a question is answered however unsure.
  unsure.heard_confidence = 0.6;
  EXPECT_TRUE(agent.RunTurn(unsure).proposal);
  TurnInput question{"what is my set speed", testing::RainScene(), std::nullopt};
  question.heard_confidence = 0.02;
  EXPECT_NE(agent.RunTurn(question).response.find("set speed"), std::string::npos);
}

TEST(Replay, SpokenLinesAreHeardAndRun) {
  TempDir dir;
  std::ofstream(dir.file("set.wav"), std::ios::binary) << EncodeWav(Say("set the speed to forty"));
  std::ofstream(dir.file("yes.wav"), std::ios::binary) << EncodeWav(Say("yes please"));
  const std::string text =
      "{\"audio\": \"set.wav\", \"scene\": {\"weather\": \"rain\", \"road_type\": \"urban\"}}\n"
      "{\"audio\": \"yes.wav\"}\n";
  Result<std::vector<ReplayTurn>> turns = ParseReplay(text, "spoken.jsonl", dir.path());
  ASSERT_TRUE(turns.ok()) << turns.status().message();
  ScriptedSessionOptions o;
  o.start = testing::DowntownTelemetry();
  // A recogniser of its own, as `scadas replay` has (its noise estimate
  // carries over from one utterance to the next, docs/speech.md).
  Result<std::unique_ptr<SpeechRecognizer>> ears = MakePocketSphinxRecognizer();
  ASSERT_TRUE(ears.ok()) << ears.status().message();
  o.recognizer = ears->get();
  Result<std::vector<TurnTrace>> traces =
      RunScriptedSession("spoken.jsonl", *turns, MakeLocalModules(), nullptr, o);
  ASSERT_TRUE(traces.ok()) << traces.status().message();
  ASSERT_EQ(traces->size(), 2u);
  EXPECT_EQ((*traces)[0].utterance, "set the speed to forty");
  EXPECT_TRUE((*traces)[0].heard_confidence);
  ASSERT_TRUE((*traces)[0].proposal);
  ASSERT_TRUE((*traces)[1].command) << (*traces)[1].response;
  EXPECT_EQ((*traces)[1].command->call.arguments["speed"], 40);
}

TEST(Replay, ABadAudioLineRunsNothingAndNamesTheLine) {
  TempDir dir;
  std::ofstream(dir.file("noise.wav")) << "not audio";
  Result<std::vector<ReplayTurn>> turns =
      ParseReplay("{\"utterance\": \"what is my set speed\"}\n{\"audio\": \"noise.wav\"}\n",
                  "r.jsonl", dir.path());
  ASSERT_TRUE(turns.ok());
  ScriptedSessionOptions o;
  o.recognizer = &Ears();
  Result<std::vector<TurnTrace>> traces =
      RunScriptedSession("r.jsonl", *turns, MakeLocalModules(), nullptr, o);
  ASSERT_FALSE(traces.ok());
  EXPECT_NE(traces.status().message().find("r.jsonl:2: audio: "), std::string::npos)
      << traces.status().message();
  EXPECT_NE(traces.status().message().find("noise.wav: not a WAV file"), std::string::npos);
  EXPECT_FALSE(ParseReplay("{\"audio\": \"a.wav\", \"utterance\": \"yes\"}\n", "r", "").ok());
}

struct CliRun {
  int code = -1;
  std::string out, err;
};
CliRun Scadas(const std::string& args, const TempDir& dir) {
  const std::string err = dir.file("stderr.txt");
  FILE* p = popen((std::string(SCADAS_BINARY) + " " + args + " 2> " + err).c_str(), "r");
  CliRun r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = testing::ReadAll(err);
  return r;
}

TEST(ListenCli, PrintsEachTranscriptWithConfidenceAndTiming) {
  TempDir dir;
  std::ofstream(dir.file("gap.wav"), std::ios::binary) << EncodeWav(Say("turn on lane keeping"));
  CliRun r = Scadas("listen --json " + dir.file("gap.wav"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["text"], "turn on lane keeping");
  EXPECT_GT(j["confidence"].get<double>(), 0);
  EXPECT_GT(j["audio_s"].get<double>(), 1);
  EXPECT_GT(j["tail_ms"].get<double>(), 0);
}

TEST(ListenCli, ABadFileIsOneErrorLineNamingItAndTheFormat) {
  TempDir dir;
  std::string adpcm = WavHeader(1, 4, 16000);
  adpcm[20] = 17;  // IMA ADPCM, as some dictaphones write
  std::ofstream(dir.file("memo.wav"), std::ios::binary) << adpcm;
  CliRun r = Scadas("listen " + dir.file("memo.wav"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "scadas: error: " + dir.file("memo.wav") +
                       ": it is compressed (format 17) (expected " + kExpectedWav + ")\n");
  CliRun missing = Scadas("listen " + dir.file("none.wav"), dir);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("none.wav"), std::string::npos);
}

}  // namespace
}  // namespace scadas
