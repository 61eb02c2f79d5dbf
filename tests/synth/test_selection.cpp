#include <catch2/catch.hpp>

#include "synth/selection.hpp"

using namespace umbra;

namespace {

// A source whose 5 x 5 item buffer shows `face` + 1 everywhere, but for one neighbour of the centre when
// `broken` (its 3 x 3 neighbourhood test then fails). Selection reads only the buffer.
synth::Source source_showing(std::uint32_t face, bool broken) {
  synth::Source s;
  s.buffer.ids = Image<std::uint32_t>(5, 5, 1, face + 1);
  s.buffer.depth = Image<float>(5, 5, 1, 10.f);
  if (broken) s.buffer.ids.at(1, 2) = face + 2, s.buffer.depth.at(1, 2) = 3.f;
  s.image = Image<float>(5, 5, 1, 0.5f);
  return s;
}

synth::Candidate candidate(int source, double score) {
  synth::Candidate c;
  c.source = source;
  c.pixel = {2.5, 2.5};
  c.cos_priority = c.cos_orientation = score;
  c.range = 10;
  return c;
}

}  // namespace

TEST_CASE("selection: the best source that passes the neighbourhood test, tested lazily", "[synth]") {
  const std::uint32_t face = 7;
  const auto broken = source_showing(face, true), clear = source_showing(face, false);
  const synth::SourceSet sources = {&broken, &clear, &clear};
  synth::SelectionOptions options;

  SECTION("the best fails: the next passing one wins, the third is never tested") {
    std::vector<synth::Candidate> candidates = {candidate(0, 0.9), candidate(1, 0.6), candidate(2, 0.4)};
    const auto choice = synth::choose(sources, face, candidates, options);
    CHECK(choice.count == 1);
    CHECK(choice.candidate[0] == 1);
    CHECK_FALSE(choice.mask & synth::kNeighbourhoodFailed);
    CHECK(candidates[0].neighbourhood_tested);
    CHECK_FALSE(candidates[0].neighbourhood_ok);
    CHECK(candidates[1].neighbourhood_ok);
    CHECK_FALSE(candidates[2].neighbourhood_tested);
  }
  SECTION("equal scores: the first that passes") {
    std::vector<synth::Candidate> candidates = {candidate(0, 0.5), candidate(2, 0.5), candidate(1, 0.5)};
    CHECK(synth::choose(sources, face, candidates, options).candidate[0] == 1);
  }
  SECTION("none passes: the best of all, flagged") {
    const synth::SourceSet only_broken = {&broken, &broken};
    std::vector<synth::Candidate> candidates = {candidate(0, 0.3), candidate(1, 0.8)};
    const auto choice = synth::choose(only_broken, face, candidates, options);
    CHECK(choice.candidate[0] == 1);
    CHECK(choice.mask & synth::kNeighbourhoodFailed);
  }
  SECTION("the test off: the best score, nothing tested") {
    options.neighbourhood = false;
    std::vector<synth::Candidate> candidates = {candidate(0, 0.9), candidate(1, 0.6)};
    const auto choice = synth::choose(sources, face, candidates, options);
    CHECK(choice.candidate[0] == 0);
    CHECK_FALSE(choice.mask & synth::kNeighbourhoodFailed);
    CHECK_FALSE(candidates[0].neighbourhood_tested);
  }
}
