// Predictive power of a measure for slip onsets, beyond eyeballing event-aligned curves:
// at every stick sample t, the label is 1 when a slip starts within (t, t + h] and the
// score is the measure at t (or its derivative). The ROC AUC is the probability that a
// sample before a slip scores higher than one that is not (ties count 1/2; the
// Mann-Whitney statistic), with DeLong's variance for the confidence interval.
// Samples inside a slip [start, end) and the last h samples (label not observable) are
// left out. Neighbouring samples are correlated, so DeLong's interval (which assumes
// independent samples) is optimistic; the block bootstrap interval resamples whole
// blocks of consecutive samples and is the honest one for autocorrelated measures.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "forcescape/correlate/epoch_average.hpp"

namespace forcescape::correlate {

struct RocAuc {
  double auc = 0.5;
  double std_error = 0;          // DeLong
  double ci_low = 0, ci_high = 1;  // DeLong, clipped to [0, 1]
  std::size_t positives = 0, negatives = 0;
};

// scores and labels (0/1) of equal length; NaN scores are refused. level: e.g. 0.95.
RocAuc roc_auc(std::span<const double> scores, std::span<const std::uint8_t> labels,
               double level = 0.95);

struct PredictionOptions {
  std::size_t horizon = 1;       // h, samples
  double level = 0.95;
  std::size_t bootstrap = 0;     // block-bootstrap replicates (0: none)
  std::size_t block = 0;         // bootstrap block length (0: 10 h)
  std::uint64_t seed = 1;
};

struct SlipPrediction {
  RocAuc roc;
  double boot_low = 0, boot_high = 1;  // percentile interval; NaN when bootstrap == 0
  std::size_t samples = 0;             // evaluated samples
};

SlipPrediction slip_predictive_power(std::span<const double> measure,
                                     std::span<const EventSpan> events,
                                     const PredictionOptions& options);

}  // namespace forcescape::correlate
