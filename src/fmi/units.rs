//! SI base-unit exponents of the units our variables use (FMI 2.0 UnitDefinitions, §2.2.2: an empty
//! <BaseUnit/> declares a unit dimensionless, so every dimensional unit must be listed here;
//! tests/it/model_description_units.rs checks the written exponents against its own table).

/// Exponents of (kg, m, s, A) for a unit symbol; None if we do not know it.
pub fn base_exponents(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "1" => [0, 0, 0, 0],
        "s" => [0, 0, 1, 0],
        "m" => [0, 1, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "m/s2" => [0, 1, -2, 0],
        "kg" => [1, 0, 0, 0],
        "kg/m3" => [1, -3, 0, 0],
        "Hz" => [0, 0, -1, 0],
        "1/s" => [0, 0, -1, 0],
        "N" => [1, 1, -2, 0],
        "N/m" => [1, 0, -2, 0],
        "N.s/m" => [1, 0, -1, 0],
        "N/A" => [1, 1, -2, -1],
        "A" => [0, 0, 0, 1],
        "V" => [1, 2, -3, -1],
        "Ohm" => [1, 2, -3, -2],
        "H" => [1, 2, -2, -2],
        _ => return None,
    })
}
