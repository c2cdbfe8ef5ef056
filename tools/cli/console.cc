#include "tools/cli/console.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>

namespace adam::cli {

std::ostream* StderrTerminal() { return isatty(STDERR_FILENO) == 1 ? &std::cerr : nullptr; }

Progress::Progress(std::ostream* terminal) : terminal_(terminal) {}

Progress::~Progress() { Clear(); }

void Progress::Start(const std::string& step) {
  step_ = step;
  last_ = {};
  Draw("adam: " + step + " ...");
}

void Progress::Update(const std::string& what, long done, long total) {
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  Draw("adam: " + step_ + ": " + what + " " + std::to_string(done) + "/" + std::to_string(total));
}

void Progress::Clear() {
  if (!terminal_ || drawn_ == 0) return;
  *terminal_ << '\r' << std::string(drawn_, ' ') << '\r' << std::flush;
  drawn_ = 0;
}

void Progress::Draw(const std::string& line) {
  if (!terminal_) return;
  // Padded over the previous line's tail, so a shorter line leaves nothing behind.
  const std::size_t width = std::max(line.size(), drawn_);
  *terminal_ << '\r' << line << std::string(width - line.size(), ' ') << std::flush;
  drawn_ = line.size();
}

}  // namespace adam::cli
