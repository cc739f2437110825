// DecileProgress (fopid/progress.hpp).
#include "fopid/progress.hpp"

#include <algorithm>
#include <iomanip>
#include <ostream>

namespace fopid {

void DecileProgress::update(unsigned long long done, unsigned long long total,
                            double elapsed_seconds, const std::string& detail) {
  const unsigned long long clamped = total == 0 ? 1 : std::min(done, total);
  const unsigned long long of = total == 0 ? 1 : total;
  const int tenths = static_cast<int>(clamped * 10 / of);
  if (tenths <= reported_tenths_) return;
  reported_tenths_ = tenths;
  std::ostream& o = *out_;
  const std::ios::fmtflags flags = o.flags();
  const std::streamsize precision = o.precision();
  o << label_ << ": " << tenths * 10 << " % (" << done << "/" << total << ")";
  if (!detail.empty()) o << ", " << detail;
  o << std::fixed << std::setprecision(1) << ", " << elapsed_seconds << " s";
  if (clamped < of && clamped > 0) {
    const double left =
        elapsed_seconds * static_cast<double>(of - clamped) / static_cast<double>(clamped);
    o << ", ~" << left << " s left";
  }
  o << "\n" << std::flush;
  o.flags(flags);
  o.precision(precision);
}

}  // namespace fopid
