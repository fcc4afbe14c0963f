// Dataset-level BOP19 scoring against bop_toolkit's rules (eval_calc_errors, eval_calc_scores,
// pose_matching, score, eval_bop19_pose), each transcribed independently here.
#include <catch2/catch.hpp>

#include <heatpose/metrics/bop_evaluation.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <vector>

using namespace heatpose;

namespace {

// numpy.mean for n <= 128 written out as numpy's pairwise_sum does it: eight running sums,
// combined as ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)), then the tail in order.
double numpy_mean_small(const std::vector<double>& a) {
  const std::size_t n = a.size();
  double s = 0;
  if (n < 8) {
    for (double v : a) s += v;
  } else {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[static_cast<std::size_t>(j)];
    std::size_t i = 8;
    while (i + 8 <= n) {
      for (int j = 0; j < 8; ++j) r[j] += a[i + static_cast<std::size_t>(j)];
      i += 8;
    }
    s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) s += a[i];
  }
  return s / static_cast<double>(n);
}

// The matching and recall of bop_toolkit, transcribed on a dense layout: per image a list of
// ground truths, per (image, object) a score-ordered list of estimates with an error matrix.
struct Image {
  std::vector<int> gt_obj;
  std::vector<double> visib;
  std::map<int, int> inst_count;  // target objects
  // estimates per object: (score, errors[gt] for the object's gts, inf elsewhere)
  std::map<int, std::vector<std::pair<double, std::vector<double>>>> estimates;
};

double reference_recall(const std::vector<Image>& images, double th, double visib_gt_min) {
  int tp = 0, total = 0;
  for (const Image& im : images) {
    const std::size_t g = im.gt_obj.size();
    std::vector<bool> valid(g, false);
    if (visib_gt_min >= 0) {
      for (std::size_t i = 0; i < g; ++i) valid[i] = im.inst_count.count(im.gt_obj[i]) && im.visib[i] >= visib_gt_min;
    } else {
      // Most visible first; among equals the lower index first.
      std::vector<std::size_t> order(g);
      for (std::size_t i = 0; i < g; ++i) order[i] = i;
      for (std::size_t a = 0; a < g; ++a)
        for (std::size_t b = a + 1; b < g; ++b)
          if (im.visib[order[b]] > im.visib[order[a]] ||
              (im.visib[order[b]] == im.visib[order[a]] && order[b] < order[a]))
            std::swap(order[a], order[b]);
      std::map<int, int> left = im.inst_count;
      for (std::size_t i : order)
        if (left.count(im.gt_obj[i]) && left[im.gt_obj[i]] > 0) valid[i] = true, --left[im.gt_obj[i]];
    }
    for (bool v : valid) total += v;
    for (const auto& entry : im.estimates) {
      const auto& obj = entry.first;
      const auto& ests = entry.second;  // a reference, not a structured binding: lambdas capture it in C++17
      // The inst_count best scores (ties: file order), in that order.
      std::vector<std::size_t> idx(ests.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
      std::stable_sort(idx.begin(), idx.end(),
                       [&](std::size_t a, std::size_t b) { return ests[a].first > ests[b].first; });
      idx.resize(std::min<std::size_t>(idx.size(), static_cast<std::size_t>(im.inst_count.at(obj))));
      std::vector<bool> used(g, false);
      for (std::size_t e : idx) {
        std::size_t best = g;
        for (std::size_t i = 0; i < g; ++i) {
          if (im.gt_obj[i] != obj || !valid[i] || used[i]) continue;
          const double err = ests[e].second[i];
          if (err < th && (best == g || err < ests[e].second[best])) best = i;
        }
        if (best < g) used[best] = true, ++tp;
      }
    }
  }
  return total > 0 ? static_cast<double>(tp) / total : 0.0;
}

// The same data in heatpose's form.
struct Converted {
  std::vector<BopTarget> targets;
  BopGroundTruths gts;
  std::vector<BopErrorRecord> records;
};

Converted convert(const std::vector<Image>& images) {
  Converted c;
  for (std::size_t n = 0; n < images.size(); ++n) {
    const Image& im = images[n];
    const int im_id = static_cast<int>(n);
    for (const auto& [obj, count] : im.inst_count) c.targets.push_back({1, im_id, obj, count});
    auto& g = c.gts[{1, im_id}];
    for (std::size_t i = 0; i < im.gt_obj.size(); ++i) g.push_back({im.gt_obj[i], im.visib[i]});
    for (const auto& [obj, ests] : im.estimates) {
      // eval_calc_errors keeps the inst_count best-scored estimates.
      struct Row {
        int scene_id, im_id, obj_id;
        double score;
      };
      std::vector<Row> rows;
      for (const auto& e : ests) rows.push_back({1, im_id, obj, e.first});
      const std::vector<BopTarget> one = {{1, im_id, obj, im.inst_count.at(obj)}};
      for (const auto& [index, est_id] : bop_select_estimates(one, rows)) {
        BopErrorRecord r;
        r.scene_id = 1, r.im_id = im_id, r.obj_id = obj, r.est_id = est_id, r.score = ests[index].first;
        for (std::size_t i = 0; i < im.gt_obj.size(); ++i)
          if (im.gt_obj[i] == obj) r.errors.push_back({static_cast<int>(i), {ests[index].second[i]}});
        c.records.push_back(r);
      }
    }
  }
  return c;
}

}  // namespace

TEST_CASE("BOP19 thresholds are numpy's arange values, bit for bit", "[metrics][bop]") {
  const std::vector<double> th = bop19_correct_thresholds();
  REQUIRE(th.size() == 10);
  const double expected[10] = {
      0x1.999999999999ap-5, 0x1.999999999999ap-4, 0x1.3333333333334p-3, 0x1.999999999999ap-3, 0x1.0p-2,
      0x1.3333333333333p-2, 0x1.6666666666667p-2, 0x1.999999999999ap-2, 0x1.ccccccccccccdp-2, 0x1.0p-1};
  for (int k = 0; k < 10; ++k) CHECK(th[static_cast<std::size_t>(k)] == expected[k]);
  CHECK(th[5] == 0.3);
  CHECK(th[5] != 0.05 * 6);  // the old heatpose rule: 0.30000000000000004
  CHECK(th[2] == 0.15000000000000002);
  const std::vector<double> px = bop19_mspd_thresholds();
  REQUIRE(px.size() == 10);
  for (int k = 0; k < 10; ++k) CHECK(px[static_cast<std::size_t>(k)] == 5.0 * (k + 1));
}

TEST_CASE("numpy_mean sums pairwise as numpy does", "[metrics][bop]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t n : {1u, 3u, 7u, 8u, 10u, 17u, 100u, 128u}) {
    std::vector<double> a(n);
    for (double& v : a) v = u(rng) < 0.2 ? 1e16 * u(rng) : u(rng);  // magnitudes where order matters
    CHECK(numpy_mean(a) == numpy_mean_small(a));
  }
  // Above 128 values numpy halves (rounded down to a multiple of 8) and recurses.
  std::vector<double> big(300);
  for (double& v : big) v = u(rng) < 0.1 ? 1e15 : u(rng);
  const std::vector<double> left(big.begin(), big.begin() + 144), right(big.begin() + 144, big.end());
  CHECK(numpy_mean(big) == (numpy_mean_small(left) * 144 + numpy_mean_small(right) * 156) / 300);
  // The order is observable: a naive running sum differs on this input.
  const std::vector<double> tricky = {1e16, 1, 1, 1, 1, 1, 1, 1, -1e16, 1};
  double naive = 0;
  for (double v : tricky) naive += v;
  CHECK(numpy_mean(tricky) != naive / 10);
  CHECK(std::isnan(numpy_mean({})));
}

TEST_CASE("BOP matching: greedy by error in score order, not by score order alone", "[metrics][bop]") {
  // 10 images, two instances of object 1 each. The better-scored estimate lies on the second
  // instance; in two images the second estimate is wrong. bop_toolkit: 18 of 20 = 0.9 at every
  // threshold from 0.05 on. Pairing instance k with the k-th best estimate gives 0.1.
  std::vector<Image> images(10);
  const double inf = std::numeric_limits<double>::infinity();
  for (int n = 0; n < 10; ++n) {
    Image& im = images[static_cast<std::size_t>(n)];
    im.gt_obj = {1, 1};
    im.visib = {0.9, 0.8};
    im.inst_count = {{1, 2}};
    const bool bad = n >= 8;
    im.estimates[1] = {{0.9, {0.6, 0.01}}, {0.8, {bad ? 0.7 : 0.02, bad ? 0.9 : 0.6}}};
  }
  const Converted c = convert(images);
  const auto r = bop_recalls(c.targets, c.gts, c.records, bop19_correct_thresholds(), 1);
  REQUIRE(r);
  CHECK(r->num_targets == 20);
  for (double recall : r->recalls[0]) CHECK(recall == 0.9);
  CHECK(r->average_recall == Approx(0.9).epsilon(1e-15));
  for (const double th : bop19_correct_thresholds()) CHECK(reference_recall(images, th, -1) == 0.9);
  // The one-to-one assignment at +inf: every estimate takes its closest free instance.
  const auto assigned = bop_assign(c.targets, c.gts, c.records, inf);
  REQUIRE(assigned);
  CHECK((*assigned)[0] == 1);
  CHECK((*assigned)[1] == 0);
}

TEST_CASE("BOP matching equals the transcribed rule on random datasets", "[metrics][bop]") {
  std::mt19937_64 rng(19);
  std::uniform_int_distribution<int> count(0, 4), objs(1, 3);
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<double> thresholds = bop19_correct_thresholds();
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Image> images(5);
    for (Image& im : images) {
      const int g = count(rng) + 1;
      for (int i = 0; i < g; ++i) {
        im.gt_obj.push_back(objs(rng));
        im.visib.push_back(u(rng) < 0.3 ? 0.5 : std::round(u(rng) * 10) / 10);  // many ties
      }
      for (int obj = 1; obj <= 3; ++obj) {
        if (u(rng) < 0.3) continue;
        im.inst_count[obj] = count(rng) + 1;
        auto& ests = im.estimates[obj];
        const int e = count(rng);
        for (int k = 0; k < e; ++k) {
          std::vector<double> errors(static_cast<std::size_t>(g));
          for (double& v : errors) {
            const double x = u(rng);
            // Errors exactly on a threshold, exact ties, and plain values.
            v = x < 0.2 ? thresholds[static_cast<std::size_t>(count(rng) * 2)] : x < 0.3 ? 0.25 : 0.6 * u(rng);
          }
          ests.push_back({u(rng) < 0.3 ? 0.5 : u(rng), errors});  // equal scores keep file order
        }
        if (ests.empty()) im.estimates.erase(obj);
      }
    }
    const Converted c = convert(images);
    for (const double visib_gt_min : {-1.0, 0.5}) {
      const auto r = bop_recalls(c.targets, c.gts, c.records, thresholds, 1, visib_gt_min);
      REQUIRE(r);
      for (std::size_t k = 0; k < thresholds.size(); ++k) {
        CAPTURE(trial, visib_gt_min, k);
        CHECK(r->recalls[0][k] == reference_recall(images, thresholds[k], visib_gt_min));
      }
    }
  }
}

TEST_CASE("BOP matching: strict thresholds, visibility, inst_count and bad records", "[metrics][bop]") {
  Image im;
  im.gt_obj = {1, 1, 2};
  im.visib = {0.2, 0.9, 0.5};
  im.inst_count = {{1, 1}, {2, 1}};
  // Object 1: one valid instance (the more visible, gt 1). The estimate lies on gt 0 exactly
  // at the threshold 0.3 and far from gt 1: no match, and gt 0 is not counted.
  im.estimates[1] = {{0.9, {0.3, 0.5, 0}}};
  im.estimates[2] = {{0.4, {0, 0, 0.3}}, {0.3, {0, 0, 0.01}}};  // only the best-scored one counts
  const Converted c = convert({im});
  REQUIRE(c.records.size() == 2);  // inst_count 1 per object
  const auto at = [&](double th) {
    return (*bop_recalls(c.targets, c.gts, c.records, std::vector<double>{th}, 1)).recalls[0][0];
  };
  CHECK(at(0.3) == 0.0);                  // 0.3 < 0.3 is false
  CHECK(at(0.30000000000000004) == 0.5);  // the naive threshold would count object 2's estimate
  CHECK(at(0.31) == 0.5);
  // visib_gt_min 0.2 (>=): gt 0 (visib_fract exactly 0.2) becomes valid and matches at 0.31.
  const auto r = bop_recalls(c.targets, c.gts, c.records, std::vector<double>{0.31}, 1, 0.2);
  REQUIRE(r);
  CHECK(r->num_targets == 3);
  CHECK(r->recalls[0][0] == Approx(2.0 / 3.0));
  // Bad input.
  std::vector<BopErrorRecord> stray = c.records;
  stray[0].obj_id = 7;
  CHECK_FALSE(bop_recalls(c.targets, c.gts, stray, bop19_correct_thresholds(), 1));
  std::vector<BopErrorRecord> two_values = c.records;
  two_values[0].errors[0].second.push_back(0.1);
  CHECK_FALSE(bop_recalls(c.targets, c.gts, two_values, bop19_correct_thresholds(), 1));
  std::vector<BopErrorRecord> out_of_range = c.records;
  out_of_range[0].errors[0].first = 9;
  CHECK_FALSE(bop_recalls(c.targets, c.gts, out_of_range, bop19_correct_thresholds(), 1));
  CHECK_FALSE(bop_recalls(c.targets, c.gts, c.records, std::vector<double>{}, 1));
  CHECK_FALSE(bop_recalls(c.targets, c.gts, c.records, bop19_correct_thresholds(), 1, std::nan("")));
}

TEST_CASE("BOP dataset tables: symmetric objects and test image widths", "[metrics][bop]") {
  CHECK(bop_symmetric_object_ids("lm") == std::vector<int>{3, 7, 10, 11});
  CHECK(bop_symmetric_object_ids("lmo") == std::vector<int>{10, 11});
  CHECK(bop_symmetric_object_ids("unknown").empty());
  CHECK(bop_test_image_width("lmo") == 640);
  CHECK(bop_test_image_width("tless") == 720);
  CHECK(bop_test_image_width("itodd") == 1280);
  CHECK(bop_test_image_width("unknown") == 0);
}
