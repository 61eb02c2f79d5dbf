#pragma once
// TSan build: tbb::parallel_pipeline for the one shape umbra uses: a serial input filter, a parallel middle
// filter, a serial in-order output filter. The inputs are all taken first, the middle runs over them on the pool,
// the outputs are consumed in input order.
#include <functional>
#include <optional>
#include <vector>

#include "tbb/shim_pool.h"

namespace tbb {

enum class filter_mode { parallel, serial_in_order, serial_out_of_order };

class flow_control {
 public:
  void stop() { stopped_ = true; }
  bool stopped() const { return stopped_; }

 private:
  bool stopped_ = false;
};

template <typename In, typename Out>
struct filter {
  filter_mode mode;
  std::function<Out(In)> body;
};
template <typename Out>
struct filter<void, Out> {
  filter_mode mode;
  std::function<Out(flow_control&)> body;
};

template <typename In, typename Out, typename Body>
filter<In, Out> make_filter(filter_mode mode, const Body& body) {
  return {mode, body};
}

template <typename A, typename B>
struct filter_chain {
  filter<void, A> first;
  filter<A, B> middle;
};
template <typename A, typename B>
filter_chain<A, B> operator&(const filter<void, A>& first, const filter<A, B>& middle) {
  return {first, middle};
}
template <typename A, typename B>
struct full_chain {
  filter_chain<A, B> head;
  filter<B, void> last;
};
template <typename A, typename B>
full_chain<A, B> operator&(const filter_chain<A, B>& head, const filter<B, void>& last) {
  return {head, last};
}

template <typename A, typename B>
void parallel_pipeline(std::size_t, const full_chain<A, B>& chain) {
  std::vector<A> inputs;
  for (;;) {
    flow_control control;
    A item = chain.head.first.body(control);
    if (control.stopped()) break;
    inputs.push_back(std::move(item));
  }
  std::vector<std::optional<B>> outputs(inputs.size());
  shim::Pool::instance().run(inputs.size(), [&](std::size_t i) { outputs[i].emplace(chain.head.middle.body(inputs[i])); });
  for (auto& o : outputs) chain.last.body(std::move(*o));
}

}  // namespace tbb
