#pragma once
// Numbers in a unit that is a power of ten of the SI unit (mm = 10^-3 m), read and written so a
// value survives the trip exactly: a log written from a stored run and replayed stores the same
// bits (issue 18, `daq export`). Reading "0.0123" mm as fl(fl(0.0123) * 1e-3) would not do: the
// product of two roundings misses about 2 % of all doubles, so some metre values (the virtual
// rig's, a calibrated sensor's) could never be written in mm. Instead the decimal exponent is
// shifted in the text, so the metre value is the one correctly rounded double of the decimal the
// field spells, and the writer prints the shortest decimal of the metre value, shifted back.
#include <optional>
#include <string>
#include <string_view>

namespace rigtwin::daq {

/// The double nearest to `inToken` x 10^inUnitExp10 (a field in mm: inUnitExp10 = -3), parsed as
/// strictly as model::parse_number (the whole token, optional leading '+'; "inf"/"nan" come back
/// as themselves); std::nullopt for anything that is not a number or whose SI value is out of a
/// double's range.
[[nodiscard]] std::optional<double> parse_decimal_in_unit(std::string_view inToken, int inUnitExp10) noexcept;

/// Appends inValue_si / 10^inUnitExp10 as the shortest decimal that parse_decimal_in_unit reads
/// back to the identical bits (-0 stays "-0"); fixed notation for everyday magnitudes, scientific
/// for very small or large ones. Non-finite values append nothing (an empty field).
void append_decimal_in_unit(std::string& out, double inValue_si, int inUnitExp10);

}  // namespace rigtwin::daq
