// The analysis commands (`retrieve`, `embed`, `predict`) run as a user runs them, on a
// dataset folder this test writes by hand (docs/dataset_format.md); their figures are
// checked against the library computed on the same signatures.
#include <unistd.h>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "il/analysis/distance_matrix.h"
#include "il/analysis/embedding.h"
#include "il/analysis/retrieval.h"
#include "il/analysis/weight_fitting.h"
#include "il/core/atomic_file.h"
#include "il/core/mesh_io.h"
#include "il/core/random.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/procedural.h"

namespace il {
namespace {

namespace fs = std::filesystem;
using namespace landscape;
using namespace analysis;

// The test binary sits in build/tests, the tool in build/bin.
const fs::path kTool = IL_LANDSCAPE_BIN;
// One folder per process: ctest runs each TEST as its own process, two at a time, and
// every run() here writes stdout.txt / stderr.txt.
const fs::path kRoot = fs::path(IL_TEST_OUTPUT_DIR) /
                       ("analysis_cli_" + std::to_string(static_cast<long>(::getpid())));

struct ToolRun {
  int code = -1;
  std::string out, err;
};

ToolRun run(const std::string& args) {
  const fs::path o = kRoot / "stdout.txt", e = kRoot / "stderr.txt";
  const std::string cmd = kTool.string() + " " + args + " >" + o.string() + " 2>" + e.string();
  const int status = std::system(cmd.c_str());
  ToolRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(o);
  r.err = readFile(e);
  return r;
}

Signature makeSignature(int cls, Rng& rng) {
  Signature s;
  s.scene_name = "hand_made";
  s.settings.bins = 8;
  s.settings.time_spans = 8;
  s.spans.resize(8);
  for (int k = 0; k < 8; ++k) {
    s.spans[k].active_sensors = 2;
    s.spans[k].end_time_seconds = 0.5 * (k + 1);
    for (auto& h : s.spans[k].histograms) {
      h.resize(8);
      double sum = 0.0;
      for (int b = 0; b < 8; ++b) sum += h[b] = rng.uniform() + (k >= 2 && b == 3 * cls ? 0.6 : 0);
      for (double& v : h) v /= sum;
    }
  }
  return s;
}

struct HandDataset {
  fs::path dir;
  std::vector<std::string> items, labels;
  std::vector<Signature> sigs;
};

/// 3 classes x 4 items; line 2 of the index is a failed item that must be skipped.
HandDataset writeDataset(const fs::path& dir) {
  fs::remove_all(dir);
  HandDataset ds;
  ds.dir = dir;
  const char* classes[] = {"ball", "crate", "cup"};
  Rng rng(5);
  std::ostringstream index;
  for (int i = 0; i < 12; ++i) {
    const int c = i % 3;
    const std::string item = std::string(classes[c]) + "_" + std::to_string(i / 3);
    const Signature sig = makeSignature(c, rng);
    writeSignatureBinary(dir / "items" / item / "signature.sig", sig);
    const float s = 0.5f + 0.1f * i;
    const TriangleMesh mesh = c == 0   ? scenes::makeSphere(s)
                              : c == 1 ? scenes::makeBox(Vec3f(s, 0.7f * s, 0.4f * s))
                                       : scenes::makeCup(0.3f * s, s);
    savePly(dir / "items" / item / "object.ply", mesh);
    index << R"({"item":")" << item << R"(","ordinal":)" << i
          << R"(,"object":"builtin:x","label":")" << classes[c]
          << R"(","variant":"","status":"done","signature":"items/)" << item
          << R"(/signature.sig","mesh":"items/)" << item
          << R"(/object.ply","scene_hash":"0","seed":1})"
          << "\n";
    if (i == 0) {
      index << R"({"item":"broken","ordinal":1,"object":"x.obj","label":"cup","variant":"",)"
            << R"("status":"failed","error":"x.obj: cannot open","scene_hash":"0","seed":1})"
            << "\n";
    }
    ds.items.push_back(item);
    ds.labels.push_back(classes[c]);
    ds.sigs.push_back(sig);
  }
  writeTextAtomically(dir / "index.jsonl", index.str());
  return ds;
}

/// Value of the row whose first two CSV fields are (scope, name) in map.csv.
double mapValue(const fs::path& file, const std::string& scope, const std::string& name) {
  std::istringstream in(readFile(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(scope + "," + name + ",", 0) == 0) {
      return std::stod(line.substr(line.rfind(',') + 1));
    }
  }
  ADD_FAILURE() << "no row " << scope << "," << name << " in " << file;
  return -1.0;
}

std::size_t lineCount(const fs::path& file) {
  std::istringstream in(readFile(file));
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class AnalysisCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kTool))
        << kTool << " is not built (cmake --build ... --target landscape)";
    fs::create_directories(kRoot);
  }
};

TEST_F(AnalysisCli, RetrieveMatchesTheLibrary) {
  const HandDataset ds = writeDataset(kRoot / "ds");
  const fs::path out = kRoot / "retrieve";
  const ToolRun r = run("retrieve " + ds.dir.string() + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const RetrievalEvaluation truth = evaluateRetrieval(signatureDistanceMatrix(ds.sigs), ds.labels);
  EXPECT_NEAR(mapValue(out / "map.csv", "all", "all"), truth.map, 1e-8);
  EXPECT_NEAR(mapValue(out / "map.csv", "class", "crate"), truth.classes[1].map, 1e-8);
  EXPECT_NEAR(mapValue(out / "map.csv", "item", "cup_2"), truth.average_precision[8], 1e-8);
  // 3 classes + overall, 11 recall levels each, plus the header.
  EXPECT_EQ(lineCount(out / "pr_curve.csv"), 1u + 4u * 11u);
  EXPECT_TRUE(fs::exists(out / "pr_curve.svg"));
  EXPECT_NE(r.out.find("crate"), std::string::npos);
  EXPECT_EQ(r.out.find("broken"), std::string::npos);  // the failed item is not analysed

  // Query mode: the nearest items of an item, itself excluded.
  const ToolRun q = run("retrieve " + ds.dir.string() + " --query crate_1 -k 3");
  ASSERT_EQ(q.code, 0) << q.err;
  const DistanceMatrix d = signatureDistanceMatrix(ds.sigs);
  const auto nb = nearestNeighbours(std::span(d.values()).subspan(4 * 12, 12), 3, 4);
  const std::size_t first = q.out.find("\n") + 1;
  EXPECT_NE(q.out.find(ds.items[nb[0].index], first), std::string::npos) << q.out;
  EXPECT_EQ(q.out.find("crate_1"), std::string::npos) << q.out;
  // A signature file as the query finds its own item at distance 0.
  const ToolRun f = run("retrieve " + ds.dir.string() + " --query " +
                        (ds.dir / "items" / "cup_3" / "signature.sig").string() + " -k 1");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.out.find("0.000000000  cup  cup_3"), std::string::npos) << f.out;
}

TEST_F(AnalysisCli, FitWeightsWritesAFileThatCompareReads) {
  const HandDataset ds = writeDataset(kRoot / "ds_fit");
  const fs::path out = kRoot / "fit";
  const ToolRun r =
      run("retrieve " + ds.dir.string() + " -o " + out.string() + " --fit-weights --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held-out"), std::string::npos);
  const AttributeWeights w = readWeightsFile(out / "weights.json");
  const ToolRun c = run("compare " + (ds.dir / "items/ball_0/signature.sig").string() + " " +
                        (ds.dir / "items/cup_1/signature.sig").string() + " --weights-file " +
                        (out / "weights.json").string());
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NEAR(std::stod(c.out), distance(ds.sigs[0], ds.sigs[5], w), 1e-8);
  const ToolRun again = run("retrieve " + ds.dir.string() + " -o " + (kRoot / "fit2").string() +
                            " --weights-file " + (out / "weights.json").string());
  EXPECT_EQ(again.code, 0) << again.err;
}

TEST_F(AnalysisCli, EmbedAndPredictWriteTheirFiles) {
  const HandDataset ds = writeDataset(kRoot / "ds_embed");
  const fs::path out = kRoot / "embed";
  const ToolRun e = run("embed " + ds.dir.string() + " -o " + out.string());
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(lineCount(out / "embedding.csv"), 13u);
  EXPECT_EQ(lineCount(out / "distances.csv"), 13u);
  for (const char* f : {"embedding.svg", "distances.svg", "class_ratio.csv", "mds_eigenvalues.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const DistanceRatios truth = classDistanceRatios(signatureDistanceMatrix(ds.sigs), ds.labels);
  std::istringstream ratios(readFile(out / "class_ratio.csv"));
  std::string line, last;
  while (std::getline(ratios, line)) last = line;
  ASSERT_EQ(last.rfind("all,12,", 0), 0u) << last;
  EXPECT_NEAR(std::stod(last.substr(last.rfind(',') + 1)), truth.overall.ratio, 1e-7);

  const ToolRun p = run("predict " + ds.dir.string() + " -o " + out.string());
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(lineCount(out / "predict.csv"), 9u);  // header + k = 1..8
  EXPECT_TRUE(fs::exists(out / "predict.svg"));
}

TEST_F(AnalysisCli, D2BaselineIsCachedUnderTheOutput) {
  const HandDataset ds = writeDataset(kRoot / "ds_d2");
  const fs::path out = kRoot / "d2";
  const ToolRun r = run("retrieve " + ds.dir.string() + " -o " + out.string() + " --descriptor d2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "d2_cache" / "cup_0.d2.json"));
  const double map = mapValue(out / "map.csv", "all", "all");
  EXPECT_GT(map, 0.0);
  // Second run reads the cache and reports the same figure.
  const auto stamp = fs::last_write_time(out / "d2_cache" / "cup_0.d2.json");
  ASSERT_EQ(run("retrieve " + ds.dir.string() + " -o " + out.string() + " --descriptor d2").code,
            0);
  EXPECT_EQ(fs::last_write_time(out / "d2_cache" / "cup_0.d2.json"), stamp);
  EXPECT_EQ(mapValue(out / "map.csv", "all", "all"), map);
  EXPECT_EQ(run("embed " + ds.dir.string() + " -o " + out.string() + " --descriptor d2").code, 0);
  EXPECT_EQ(run("retrieve " + ds.dir.string() + " --descriptor d2 --weights vorticity=2").code, 1);
}

TEST_F(AnalysisCli, BadInputIsAOneLineErrorNamingTheFile) {
  const HandDataset ds = writeDataset(kRoot / "ds_bad");
  const std::string index = readFile(ds.dir / "index.jsonl");
  writeTextAtomically(ds.dir / "index.jsonl", index + "{\"item\": \"x\", \"status\": \"done\"}\n");
  ToolRun r = run("retrieve " + ds.dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("index.jsonl:14: /label is required"), std::string::npos) << r.err;
  writeTextAtomically(ds.dir / "index.jsonl", index + "not json\n");
  r = run("embed " + ds.dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("index.jsonl:14: not valid JSON"), std::string::npos) << r.err;
  fs::remove(ds.dir / "items" / "cup_2" / "signature.sig");
  writeTextAtomically(ds.dir / "index.jsonl", index);
  r = run("predict " + ds.dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cup_2/signature.sig"), std::string::npos) << r.err;
  r = run("retrieve " + (kRoot / "no_such_dataset").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("index.jsonl"), std::string::npos) << r.err;
  r = run("retrieve " + ds.dir.string() + " --query nothing_like_it");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nothing_like_it"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace il
