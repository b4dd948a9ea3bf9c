// vibiso export signals (files/export/signal_export.h): each format read back by an independent
// reader (TableReader and strtod for CSV, libsndfile for WAV, matio for .mat) and compared with
// the replay file's datasets; selection, --period's phase reference, and the refusals.
#include "vibiso/files/export/signal_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <matio.h>
#include <sndfile.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "files/ingest_test_util.h"
#include "test_util.h"
#include "vibiso/core/format.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/ingest/mat_reader.h"
#include "vibiso/files/ingest/table_reader.h"
#include "vibiso/files/ingest/wav_reader.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

using testing::Exists;
using ::testing::HasSubstr;
using testing::ScratchDir;

// Float WAV: a sample is value / full scale rounded to float32, so it reads back within half an
// ulp of a number below 1: 2^-24 of full scale.
constexpr double kSignalExportFloatWavTol = 0x1p-24;
// PCM of b bits: the code is round(value / full scale * 2^(b-1)) (half a code), clamped to
// 2^(b-1) - 1 at exactly +full scale (one code); read back as code / 2^(b-1). One code of full
// scale covers both.
double PcmTolerance(int bits) { return std::ldexp(1.0, -(bits - 1)); }

struct FakeReplay {
  double fs = 1000.0;
  Eigen::MatrixXd y, u, u_command, uncontrolled;
};

// A replay file as docs/hdf5-schema.md section 5 lays it out (the parts export reads), written
// with the HDF5 helpers: root attributes, the four series with their attributes and, for batch
// methods, /repetitions.
// `periodic`: /u repeats exactly with the repetition (a converged batch drive).
FakeReplay WriteFakeReplay(const std::string& path, const std::string& method, int64_t n,
                           int64_t repetition, const std::string& status = "ok",
                           bool periodic = false) {
  std::mt19937_64 rng(42);
  FakeReplay r;
  r.y = testing::RandomNormal(n, 2, rng) * 0.01;
  r.u = testing::RandomNormal(n, 2, rng) * 0.3;
  if (periodic) {
    for (int64_t k = repetition; k < n; ++k) r.u.row(k) = r.u.row(k % repetition);
  }
  r.u_command = r.u * 1.1;
  r.uncontrolled = testing::RandomNormal(n, 2, rng) * 0.02;
  h5::File f(path, h5::File::Mode::kCreate);
  h5::WriteHeader(f, kReplaySchema.name, kReplaySchema.version, Provenance{});
  f.SetString("method", method);
  f.SetString("status", status);
  f.SetString("divergence", status == "diverged" ? "error 25 dB above the uncontrolled" : "");
  f.SetDouble("diverged_at_s", status == "diverged" ? 1.5 : -1.0);
  f.SetDouble("sample_rate_hz", r.fs);
  f.SetInt("n_samples", n);
  auto series = [&](const std::string& name, const Eigen::MatrixXd& m,
                    const std::vector<std::string>& names, const std::vector<std::string>& units) {
    h5::SetSeriesAttributes(f.WriteMatrix(name, m), names, units, r.fs, name);
  };
  series("y", r.y, {"geo1", "geo2"}, {"m/s", "m/s"});
  series("uncontrolled", r.uncontrolled, {"geo1", "geo2"}, {"m/s", "m/s"});
  series("u", r.u, {"piezo1", "piezo2"}, {"V", "V"});
  series("u_command", r.u_command, {"piezo1", "piezo2"}, {"V", "V"});
  if (repetition > 0) f.CreateGroup("repetitions").SetInt("repetition_samples", repetition);
  f.Close();
  return r;
}

SignalsOptions Options(const std::string& in, const std::string& out) {
  SignalsOptions o;
  o.input = in;
  o.output = out;
  return o;
}

Eigen::MatrixXd ReadWav(const std::string& path, double* fs = nullptr) {
  WavReader w(path);
  if (fs) *fs = w.fs();
  Eigen::MatrixXd m(w.frames(), w.channels());
  std::vector<int> dest;
  for (int c = 0; c < w.channels(); ++c) dest.push_back(c);
  EXPECT_EQ(w.ReadBlock(m, dest), w.frames());
  return m;
}

std::string WavString(const std::string& path, int field) {
  SF_INFO info{};
  SNDFILE* sf = sf_open(path.c_str(), SFM_READ, &info);
  if (!sf) return "(cannot open)";
  const char* s = sf_get_string(sf, field);
  std::string out = s ? s : "";
  sf_close(sf);
  return out;
}

std::vector<std::string> MatCell(const std::string& path, const std::string& name) {
  std::vector<std::string> out;
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat) return {"(cannot open)"};
  matvar_t* v = Mat_VarRead(mat, name.c_str());
  if (v && v->class_type == MAT_C_CELL) {
    const size_t n = v->dims[0] * v->dims[1];
    for (size_t i = 0; i < n; ++i) {
      matvar_t* e = Mat_VarGetCell(v, static_cast<int>(i));
      std::string s;
      const size_t len = e ? e->dims[0] * e->dims[1] : 0;
      for (size_t k = 0; k < len && e->data; ++k) {
        // Characters come back as 8-bit or (v7.3) 16-bit code units.
        s += e->data_size == 2 ? static_cast<char>(static_cast<const uint16_t*>(e->data)[k])
                               : static_cast<const char*>(e->data)[k];
      }
      out.push_back(s);
    }
  }
  if (v) Mat_VarFree(v);
  Mat_Close(mat);
  return out;
}

TEST(CeilTo125Test, RoundsUpToOneTwoFiveAndNeverGivesZero) {
  EXPECT_DOUBLE_EQ(CeilTo125(0.3), 0.5);
  EXPECT_DOUBLE_EQ(CeilTo125(0.5), 0.5);
  EXPECT_DOUBLE_EQ(CeilTo125(0.51), 1.0);
  EXPECT_DOUBLE_EQ(CeilTo125(1.0), 1.0);
  EXPECT_DOUBLE_EQ(CeilTo125(1.5), 2.0);
  EXPECT_DOUBLE_EQ(CeilTo125(7.0), 10.0);
  EXPECT_DOUBLE_EQ(CeilTo125(0.00123), 0.002);
  EXPECT_DOUBLE_EQ(CeilTo125(2000.0001), 5000.0);
  EXPECT_DOUBLE_EQ(CeilTo125(0.0), 1.0);
  for (double x : {1e-9, 3.3e-4, 0.1, 0.2, 0.7, 9.99, 123.0, 1e6}) {
    const double c = CeilTo125(x);
    EXPECT_GE(c, x);
    EXPECT_LE(c, 2.5 * x * (1 + 1e-12));
  }
}

TEST(SignalFormatTest, FromExtensionOrOptionAndRefusesOthers) {
  EXPECT_EQ(SignalFormatFromPath("a/b.CSV"), SignalFormat::kCsv);
  EXPECT_EQ(SignalFormatFromPath("x.wav"), SignalFormat::kWav);
  EXPECT_EQ(SignalFormatFromPath("x.mat"), SignalFormat::kMat);
  testing::ExpectErrorNaming([] { SignalFormatFromPath("out.xyz"); }, ErrorKind::kUsage, ".xyz",
                             "--format");
  testing::ExpectErrorNaming([] { SignalFormatFromPath("dir.d/out"); }, ErrorKind::kUsage,
                             "dir.d/out", "--format");
  testing::ExpectErrorNaming([] { SignalFormatFromString("flac", "--format"); }, ErrorKind::kUsage,
                             "--format", "flac");
  testing::ExpectErrorNaming([] { WavSubtypeFromString("pcm8"); }, ErrorKind::kUsage,
                             "--wav-subtype", "pcm8");
}

TEST(ExportSignalsTest, CsvRoundTripsEveryDoubleExactly) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "melms", 500, 0);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.csv"));
  o.signals = {"drive", "sensors"};
  const SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.rows, 500);
  EXPECT_EQ(r.outputs, std::vector<std::string>{dir.File("d.csv")});

  TableReader t(dir.File("d.csv"));
  ASSERT_TRUE(t.has_header());
  EXPECT_EQ(t.column_names(),
            (std::vector<std::string>{"time [s]", "drive:piezo1 [V]", "drive:piezo2 [V]",
                                      "sensors:geo1 [m/s]", "sensors:geo2 [m/s]"}));
  Eigen::MatrixXd back(600, 5);
  const Eigen::Index rows = t.ReadBlock(back, {0, 1, 2, 3, 4});
  ASSERT_EQ(rows, 500);
  Eigen::MatrixXd want(500, 5);
  for (Eigen::Index k = 0; k < 500; ++k) want(k, 0) = static_cast<double>(k) / rep.fs;
  want.middleCols(1, 2) = rep.u;
  want.middleCols(3, 2) = rep.y;
  EXPECT_TRUE(testing::BitEqual(back.topRows(500), want));
  // And with a reader that shares no code with vibiso.
  EXPECT_TRUE(testing::BitEqual(testing::StrtodTable(dir.File("d.csv"), 1), want));
}

TEST(ExportSignalsTest, BlockSizeDoesNotChangeTheFilesOrThePeaks) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), "melms", 1000, 0);
  for (const char* ext : {".csv", ".wav"}) {
    SignalsOptions o = Options(dir.File("r.h5"), dir.File(std::string("whole") + ext));
    o.samples = "3:998";
    o.wav_subtype = std::string(ext) == ".wav" ? std::optional(WavSubtype::kPcm24) : std::nullopt;
    const SignalsResult whole = ExportSignals(o);
    o.output = dir.File(std::string("blocks") + ext);
    o.block_rows = 7;  // 995 rows: 142 blocks of 7 and one of 1
    const SignalsResult blocks = ExportSignals(o);
    if (std::string(ext) == ".csv") {
      EXPECT_EQ(testing::ReadText(dir.File("whole.csv")),
                testing::ReadText(dir.File("blocks.csv")));
    } else {  // the WAV's date string may differ by a second: compare the samples
      EXPECT_TRUE(
          testing::BitEqual(ReadWav(dir.File("whole.wav")), ReadWav(dir.File("blocks.wav"))));
    }
    EXPECT_EQ(whole.signals[0].peak, blocks.signals[0].peak);
  }
}

TEST(ExportSignalsTest, RangeAndSamplesSelectRowsAndChannelsByNameOrIndex) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "melms", 1000, 0);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.csv"));
  o.range = "0.25:0.5";
  o.channels = "piezo2";
  SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.first_sample, 250);
  EXPECT_EQ(r.rows, 250);
  Eigen::MatrixXd back = testing::StrtodTable(dir.File("d.csv"), 1);
  ASSERT_EQ(back.cols(), 2);
  EXPECT_TRUE(testing::BitEqual(back.col(1), rep.u.block(250, 1, 250, 1)));
  EXPECT_DOUBLE_EQ(back(0, 0), 0.25);

  o.range = "0.25:";
  o.samples = "100:300";  // both: the rows in both, [250, 300)
  o.channels = "2,1";
  o.signals = {"uncontrolled"};
  r = ExportSignals(o);
  EXPECT_EQ(r.first_sample, 250);
  EXPECT_EQ(r.rows, 50);
  back = testing::StrtodTable(dir.File("d.csv"), 1);
  EXPECT_TRUE(testing::BitEqual(back.col(1), rep.uncontrolled.block(250, 1, 50, 1)));
  EXPECT_TRUE(testing::BitEqual(back.col(2), rep.uncontrolled.block(250, 0, 50, 1)));
}

TEST(ExportSignalsTest, BadSelectionsAreOneLineUsageErrorsAndWriteNothing) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), "melms", 1000, 0);
  const std::string in = dir.File("r.h5"), out = dir.File("d.csv");
  auto expect = [&](SignalsOptions o, const std::string& naming, const std::string& more) {
    testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, naming, more);
    EXPECT_FALSE(Exists(out));
  };
  SignalsOptions o = Options(in, out);
  o.range = "0.5:2";
  expect(o, "--range", "outside the record");
  o = Options(in, out);
  o.range = "-1:0.5";
  expect(o, "--range", "r.h5");
  o = Options(in, out);
  o.samples = "0:1001";
  expect(o, "--samples", "outside");
  o = Options(in, out);
  o.samples = "10";
  expect(o, "--samples", "K0:K1");
  o = Options(in, out);
  o.range = "0:0.1";
  o.samples = "500:600";
  expect(o, "no sample in common", "--samples");
  o = Options(in, out);
  o.channels = "piezo9";
  expect(o, "--channels", "piezo9");
  o = Options(in, out);
  o.channels = "3";
  expect(o, "--channels", "out of range");
  o = Options(in, out);
  o.channels = "none";
  expect(o, "--channels", "selects no channel");
  o = Options(in, out);
  o.signals = {"torque"};
  expect(o, "--signals", "torque");
  o = Options(in, out);
  o.signals = {"reference"};
  expect(o, "reference", "melms only");
  o = Options(in, dir.File("d.wav"));
  o.signals = {"drive", "sensors"};
  expect(o, "--signals", "one signal");
  o = Options(in, out);
  o.full_scale = {1.0};
  expect(o, "--full-scale", "WAV output only");
  o = Options(in, dir.File("d.ogg"));
  expect(o, ".ogg", "--format");
}

TEST(ExportSignalsTest, FloatWavRoundTripsWithinFloatRoundingAndHasItsSidecar) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "melms", 800, 0);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.wav"));
  o.command_line = "vibiso export signals r.h5 -o d.wav";
  const SignalsResult r = ExportSignals(o);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[1], dir.File("d.wav.json"));
  const ExportedSignal& s = r.signals[0];
  ASSERT_EQ(s.full_scale.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const double peak = rep.u.col(c).cwiseAbs().maxCoeff();
    EXPECT_DOUBLE_EQ(s.peak[static_cast<size_t>(c)], peak);
    EXPECT_DOUBLE_EQ(s.full_scale[static_cast<size_t>(c)], CeilTo125(peak));
  }
  double fs = 0;
  const Eigen::MatrixXd back = ReadWav(dir.File("d.wav"), &fs);
  EXPECT_EQ(fs, 1000.0);
  ASSERT_EQ(back.rows(), 800);
  for (int c = 0; c < 2; ++c) {
    const double full = s.full_scale[static_cast<size_t>(c)];
    const double err = (back.col(c) * full - rep.u.col(c)).cwiseAbs().maxCoeff();
    EXPECT_LE(err, kSignalExportFloatWavTol * full) << "channel " << c;
    EXPECT_GT(back.col(c).cwiseAbs().maxCoeff(), 0.1);  // really scaled, not all zeros
  }
  const std::string comment = WavString(dir.File("d.wav"), SF_STR_COMMENT);
  EXPECT_THAT(comment, HasSubstr("piezo1 = " + RoundTripNumber(s.full_scale[0]) + " V"));
  EXPECT_THAT(WavString(dir.File("d.wav"), SF_STR_TITLE), HasSubstr("drive (/u)"));

  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(dir.File("d.wav.json")));
  EXPECT_EQ(j["sample_rate_hz"], 1000.0);
  EXPECT_EQ(j["subtype"], "float");
  EXPECT_EQ(j["channels"][1]["name"], "piezo2");
  EXPECT_EQ(j["channels"][1]["unit"], "V");
  EXPECT_EQ(j["channels"][1]["full_scale"].get<double>(), s.full_scale[1]);
  EXPECT_EQ(j["source"]["sha256"], r.input_sha256);
  EXPECT_EQ(j["source"]["path"], dir.File("r.h5"));
  EXPECT_EQ(j["range"]["samples"], 800);
  EXPECT_TRUE(j["phase_reference"].is_null());
  EXPECT_EQ(j["command_line"], o.command_line);
}

TEST(ExportSignalsTest, PcmWavRoundTripsWithinOneCodeAndRefusesToClip) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "melms", 800, 0);
  for (auto [sub, bits] : {std::pair{WavSubtype::kPcm16, 16}, std::pair{WavSubtype::kPcm24, 24}}) {
    SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.wav"));
    o.wav_subtype = sub;
    o.signals = {"sensors"};
    o.full_scale = {0.05};
    const SignalsResult r = ExportSignals(o);
    const Eigen::MatrixXd back = ReadWav(dir.File("d.wav"));
    const double err = (back * 0.05 - rep.y).cwiseAbs().maxCoeff();
    EXPECT_LE(err, PcmTolerance(bits) * 0.05) << bits << " bits";
    EXPECT_GT(err, 0.0) << "quantised: the test could not see a lost code";
    EXPECT_EQ(r.signals[0].full_scale, (std::vector<double>{0.05, 0.05}));

    // A full scale below the peak: an error naming the channel, and neither file left.
    std::filesystem::remove(dir.File("d.wav"));
    std::filesystem::remove(dir.File("d.wav.json"));
    o.full_scale = {0.05, 0.001};
    testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, "geo2", "--full-scale",
                               "clip");
    EXPECT_FALSE(Exists(dir.File("d.wav")));
    EXPECT_FALSE(Exists(dir.File("d.wav.json")));
  }
  // Float keeps values beyond full scale, with a note.
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("f.wav"));
  o.signals = {"sensors"};
  o.full_scale = {0.001};
  const SignalsResult r = ExportSignals(o);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_THAT(r.notes[0], HasSubstr("beyond --full-scale"));
  const Eigen::MatrixXd back = ReadWav(dir.File("f.wav"));
  EXPECT_LE((back * 0.001 - rep.y).cwiseAbs().maxCoeff(),
            kSignalExportFloatWavTol * rep.y.cwiseAbs().maxCoeff() * 2);
}

TEST(ExportSignalsTest, MatHoldsTheSignalsNamesUnitsAndRate) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "melms", 300, 0);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.mat"));
  o.signals = {"drive", "command"};
  o.samples = "100:";
  const SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.mat_version, "7.3");
  MatReader m(dir.File("d.mat"));
  EXPECT_EQ(m.version(), "7.3");
  EXPECT_TRUE(testing::BitEqual(m.ReadSignal("drive"), rep.u.bottomRows(200)));
  EXPECT_TRUE(testing::BitEqual(m.ReadSignal("command"), rep.u_command.bottomRows(200)));
  EXPECT_EQ(m.ReadScalar("fs"), 1000.0);
  EXPECT_EQ(m.ReadScalar("t0"), 0.1);
  EXPECT_EQ(m.ReadScalar("first_sample"), 100.0);
  EXPECT_EQ(MatCell(dir.File("d.mat"), "channel_names"),
            (std::vector<std::string>{"piezo1", "piezo2", "piezo1", "piezo2"}));
  EXPECT_EQ(MatCell(dir.File("d.mat"), "units"), (std::vector<std::string>{"V", "V", "V", "V"}));
  EXPECT_EQ(MatCell(dir.File("d.mat"), "signals"), (std::vector<std::string>{"drive", "command"}));
  EXPECT_EQ(m.Find("period_start_s"), nullptr);
}

TEST(ExportSignalsTest, PeriodIsTheLastCompleteRepetitionWithItsPhaseReference) {
  ScratchDir dir;
  // 3.5 repetitions of 200 samples: the last complete one is repetition 2, samples [400, 600).
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "fdcb", 700, 200);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("p.mat"));
  o.period = true;
  const SignalsResult r = ExportSignals(o);
  ASSERT_TRUE(r.period.has_value());
  EXPECT_EQ(r.period->start_sample, 400);
  EXPECT_EQ(r.period->repetition, 2);
  EXPECT_DOUBLE_EQ(r.period->start_s, 0.4);
  EXPECT_DOUBLE_EQ(r.period->period_s, 0.2);
  const Eigen::MatrixXd last = rep.u.middleRows(400, 200);
  const double change =
      std::sqrt((last - rep.u.middleRows(200, 200)).squaredNorm() / last.squaredNorm());
  EXPECT_NEAR(r.period->change_from_previous, change, 1e-12 * change);
  ASSERT_EQ(r.notes.size(), 1u);  // random repetitions: far from converged, and said so
  EXPECT_THAT(r.notes[0], HasSubstr("may not have converged"));
  MatReader m(dir.File("p.mat"));
  EXPECT_TRUE(testing::BitEqual(m.ReadSignal("drive"), last));
  EXPECT_EQ(m.ReadScalar("period_start_s"), 0.4);
  EXPECT_EQ(m.ReadScalar("period_samples"), 200.0);
  const std::string statement = r.period->Statement("fdcb");
  EXPECT_THAT(statement, HasSubstr("sample 400"));
  EXPECT_THAT(statement, HasSubstr("congruent to 0.4 s modulo 0.2 s"));

  // The CSV states it in '#' lines above the header.
  o.output = dir.File("p.csv");
  ExportSignals(o);
  const std::string text = testing::ReadText(dir.File("p.csv"));
  EXPECT_THAT(text, HasSubstr("# period_start_sample = 400\n# period_start_s = 0.4\n"));
  EXPECT_THAT(text, HasSubstr("# phase_reference: " + statement + "\ntime [s],"));
  // And the WAV sidecar.
  o.output = dir.File("p.wav");
  ExportSignals(o);
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(dir.File("p.wav.json")));
  EXPECT_EQ(j["phase_reference"]["start_sample"], 400);
  EXPECT_EQ(j["phase_reference"]["statement"], statement);
  EXPECT_EQ(ReadWav(dir.File("p.wav")).rows(), 200);

  o.range = "0:0.1";
  testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, "--period", "--range");
}

TEST(ExportSignalsTest, PeriodOfAConvergedDriveHasNoChangeAndNoNote) {
  ScratchDir dir;
  const FakeReplay rep = WriteFakeReplay(dir.File("r.h5"), "adjoint", 650, 100, "ok", true);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("p.csv"));
  o.period = true;
  const SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.period->start_sample, 500);
  EXPECT_EQ(r.period->change_from_previous, 0.0);
  EXPECT_TRUE(r.notes.empty());
  Eigen::MatrixXd back = testing::StrtodTable(dir.File("p.csv"), 7);  // 6 '#' lines + header
  ASSERT_EQ(back.rows(), 100);
  EXPECT_TRUE(testing::BitEqual(back.rightCols(2), rep.u.topRows(100)));
}

TEST(ExportSignalsTest, PeriodOfAPerSampleMethodOrALogIsAUsageErrorNamingIt) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), "sincos", 700, 0);
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("p.csv"));
  o.period = true;
  testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, "--period", "sincos");
  EXPECT_FALSE(Exists(dir.File("p.csv")));
}

TEST(ExportSignalsTest, DivergedReplayIsRefusedUnlessAllowed) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), "melms", 300, 0, "diverged");
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("d.csv"));
  testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kInput, dir.File("r.h5"),
                             "diverged at t = 1.5 s", "--allow-diverged");
  EXPECT_FALSE(Exists(dir.File("d.csv")));
  o.allow_diverged = true;
  const SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.status, "diverged");
  EXPECT_TRUE(Exists(dir.File("d.csv")));
}

TEST(ExportSignalsTest, LogsHaveDriveSensorsAndReferenceOnly) {
  ScratchDir dir;
  Log log;
  std::mt19937_64 rng(7);
  log.u = Signals{testing::RandomNormal(400, 1, rng), 500.0, {"shaker"}, {"N"}};
  log.y = Signals{testing::RandomNormal(400, 2, rng), 500.0, {"acc1", "acc2"}, {"g", "g"}};
  WriteLog(log, dir.File("log.h5"));
  SignalsOptions o = Options(dir.File("log.h5"), dir.File("s.csv"));
  o.signals = {"sensors"};
  o.channels = "acc2";
  const SignalsResult r = ExportSignals(o);
  EXPECT_EQ(r.schema, "vibiso.log");
  EXPECT_TRUE(
      testing::BitEqual(testing::StrtodTable(dir.File("s.csv"), 1).col(1), log.y.data.col(1)));
  // A name with a comma is quoted, so the header keeps one field per column.
  log.y.names[0] = "acc,1";
  WriteLog(log, dir.File("log2.h5"));
  o = Options(dir.File("log2.h5"), dir.File("q.csv"));
  o.signals = {"sensors"};
  ExportSignals(o);
  const std::string text = testing::ReadText(dir.File("q.csv"));
  EXPECT_EQ(text.substr(0, text.find('\n')), "time [s],\"acc,1 [g]\",acc2 [g]");
  o = Options(dir.File("log.h5"), dir.File("s.csv"));
  o.signals = {"sensors"};
  for (const char* s : {"uncontrolled", "command"}) {
    o.signals = {s};
    testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, s, "replay files");
  }
  o.signals = {"drive"};
  o.channels = "";
  o.period = true;
  testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kUsage, "--period", "log");
}

TEST(ExportSignalsTest, OtherFilesAndTheInputAsOutputAreRefused) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), "melms", 100, 0);
  testing::ExpectErrorNaming([&] { ExportSignals(Options(dir.File("r.h5"), dir.File("r.h5"))); },
                             ErrorKind::kUsage, "r.h5", "unknown extension '.h5'");
  SignalsOptions o = Options(dir.File("r.h5"), dir.File("r.h5"));
  o.format = SignalFormat::kCsv;
  testing::ExpectErrorNaming([&] { ExportSignals(o); }, ErrorKind::kOutput, "r.h5");
  testing::WriteText(dir.File("t.h5"), "not hdf5");
  testing::ExpectErrorNaming([&] { ExportSignals(Options(dir.File("t.h5"), dir.File("d.csv"))); },
                             ErrorKind::kInput, "t.h5");
  EXPECT_FALSE(Exists(dir.File("d.csv")));
}

}  // namespace
}  // namespace vibiso
