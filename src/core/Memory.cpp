#include "tessera/core/Memory.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>
#include <sstream>
#include <string>

namespace tessera {

double physicalMemoryBytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long pageSize = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? static_cast<double>(pages) * static_cast<double>(pageSize) : 0.0;
}

double availableMemoryBytes() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    double kibibytes = 0.0;
    std::string unit;
    while (meminfo >> key >> kibibytes >> unit) {
        if (key == "MemAvailable:" && unit == "kB") {
            return kibibytes * 1024.0;
        }
    }
    const long pages = ::sysconf(_SC_AVPHYS_PAGES);
    const long pageSize = ::sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && pageSize > 0) {
        return static_cast<double>(pages) * static_cast<double>(pageSize);
    }
    return physicalMemoryBytes();
}

std::string humanBytes(double bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int unit = 0;
    while (bytes >= 1024.0 && unit < 6) {
        bytes /= 1024.0;
        ++unit;
    }
    std::ostringstream out;
    out.precision(bytes < 10.0 ? 2 : 3);
    out << bytes << ' ' << units[unit];
    return out.str();
}

std::uint64_t MemoryBudget::triangleLimit() const {
    // Where the machine's memory cannot be told, there is no limit to check against.
    if (!(bytes > 0.0)) {
        return UINT64_MAX;
    }
    return static_cast<std::uint64_t>(std::floor(std::max(0.0, bytes - imageBytes) / peakBytesPerTriangle));
}

std::string MemoryBudget::describeLimit() const {
    return bytes == machineBytes ? "this machine has " + humanBytes(bytes) + " available" : "the limit is " + humanBytes(bytes);
}

std::string MemoryBudget::describeNeed(std::uint64_t triangles) const {
    const double needed = static_cast<double>(triangles) * peakBytesPerTriangle;
    std::string text = std::to_string(triangles) + " triangles need about " + humanBytes(needed) + " of memory";
    if (imageBytes > 0.0) {
        text += " and " + imageName + " " + humanBytes(imageBytes) + ", " + humanBytes(needed + imageBytes) + " in all";
    }
    return text + "; " + describeLimit();
}

double MemoryBudget::bytesLeftAfter(std::uint64_t triangles) const {
    if (!(bytes > 0.0)) {
        return std::numeric_limits<double>::infinity();
    }
    return std::max(0.0, bytes - imageBytes - static_cast<double>(triangles) * peakBytesPerTriangle);
}

std::string MemoryBudget::describeLeftAfter(std::uint64_t triangles) const {
    const std::string meshes = std::to_string(triangles) + " triangles take about " +
                               humanBytes(static_cast<double>(triangles) * peakBytesPerTriangle);
    if (imageBytes > 0.0) {
        return " (" + describeLimit() + ", and " + imageName + " takes about " + humanBytes(imageBytes) +
               " of it and the scene's " + meshes + ")";
    }
    return " (" + describeLimit() + ", and the scene's " + meshes + " of it)";
}

}  // namespace tessera
