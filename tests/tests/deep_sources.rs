//! Shader functions of the sizes generators write (lookup tables as `else if` chains)
//! build, validate and run in every form, without overflowing a stack: the macro runs on
//! a stack of its own, and naga's validator and back ends (which recurse once per
//! nested block) on one that grows (`toon_core::ir::on_a_deep_stack`).

use toon_core::dsl::*;

/// A 300-branch `else if` chain: branch `i` is taken for `x` in `[i - 1, i)`.
#[shader]
pub fn long_chain(x: f32) -> f32 {
    if x < 0.0 {
        0.0
    } else if x < 1.0 {
        1.0
    } else if x < 2.0 {
        2.0
    } else if x < 3.0 {
        3.0
    } else if x < 4.0 {
        4.0
    } else if x < 5.0 {
        5.0
    } else if x < 6.0 {
        6.0
    } else if x < 7.0 {
        7.0
    } else if x < 8.0 {
        8.0
    } else if x < 9.0 {
        9.0
    } else if x < 10.0 {
        10.0
    } else if x < 11.0 {
        11.0
    } else if x < 12.0 {
        12.0
    } else if x < 13.0 {
        13.0
    } else if x < 14.0 {
        14.0
    } else if x < 15.0 {
        15.0
    } else if x < 16.0 {
        16.0
    } else if x < 17.0 {
        17.0
    } else if x < 18.0 {
        18.0
    } else if x < 19.0 {
        19.0
    } else if x < 20.0 {
        20.0
    } else if x < 21.0 {
        21.0
    } else if x < 22.0 {
        22.0
    } else if x < 23.0 {
        23.0
    } else if x < 24.0 {
        24.0
    } else if x < 25.0 {
        25.0
    } else if x < 26.0 {
        26.0
    } else if x < 27.0 {
        27.0
    } else if x < 28.0 {
        28.0
    } else if x < 29.0 {
        29.0
    } else if x < 30.0 {
        30.0
    } else if x < 31.0 {
        31.0
    } else if x < 32.0 {
        32.0
    } else if x < 33.0 {
        33.0
    } else if x < 34.0 {
        34.0
    } else if x < 35.0 {
        35.0
    } else if x < 36.0 {
        36.0
    } else if x < 37.0 {
        37.0
    } else if x < 38.0 {
        38.0
    } else if x < 39.0 {
        39.0
    } else if x < 40.0 {
        40.0
    } else if x < 41.0 {
        41.0
    } else if x < 42.0 {
        42.0
    } else if x < 43.0 {
        43.0
    } else if x < 44.0 {
        44.0
    } else if x < 45.0 {
        45.0
    } else if x < 46.0 {
        46.0
    } else if x < 47.0 {
        47.0
    } else if x < 48.0 {
        48.0
    } else if x < 49.0 {
        49.0
    } else if x < 50.0 {
        50.0
    } else if x < 51.0 {
        51.0
    } else if x < 52.0 {
        52.0
    } else if x < 53.0 {
        53.0
    } else if x < 54.0 {
        54.0
    } else if x < 55.0 {
        55.0
    } else if x < 56.0 {
        56.0
    } else if x < 57.0 {
        57.0
    } else if x < 58.0 {
        58.0
    } else if x < 59.0 {
        59.0
    } else if x < 60.0 {
        60.0
    } else if x < 61.0 {
        61.0
    } else if x < 62.0 {
        62.0
    } else if x < 63.0 {
        63.0
    } else if x < 64.0 {
        64.0
    } else if x < 65.0 {
        65.0
    } else if x < 66.0 {
        66.0
    } else if x < 67.0 {
        67.0
    } else if x < 68.0 {
        68.0
    } else if x < 69.0 {
        69.0
    } else if x < 70.0 {
        70.0
    } else if x < 71.0 {
        71.0
    } else if x < 72.0 {
        72.0
    } else if x < 73.0 {
        73.0
    } else if x < 74.0 {
        74.0
    } else if x < 75.0 {
        75.0
    } else if x < 76.0 {
        76.0
    } else if x < 77.0 {
        77.0
    } else if x < 78.0 {
        78.0
    } else if x < 79.0 {
        79.0
    } else if x < 80.0 {
        80.0
    } else if x < 81.0 {
        81.0
    } else if x < 82.0 {
        82.0
    } else if x < 83.0 {
        83.0
    } else if x < 84.0 {
        84.0
    } else if x < 85.0 {
        85.0
    } else if x < 86.0 {
        86.0
    } else if x < 87.0 {
        87.0
    } else if x < 88.0 {
        88.0
    } else if x < 89.0 {
        89.0
    } else if x < 90.0 {
        90.0
    } else if x < 91.0 {
        91.0
    } else if x < 92.0 {
        92.0
    } else if x < 93.0 {
        93.0
    } else if x < 94.0 {
        94.0
    } else if x < 95.0 {
        95.0
    } else if x < 96.0 {
        96.0
    } else if x < 97.0 {
        97.0
    } else if x < 98.0 {
        98.0
    } else if x < 99.0 {
        99.0
    } else if x < 100.0 {
        100.0
    } else if x < 101.0 {
        101.0
    } else if x < 102.0 {
        102.0
    } else if x < 103.0 {
        103.0
    } else if x < 104.0 {
        104.0
    } else if x < 105.0 {
        105.0
    } else if x < 106.0 {
        106.0
    } else if x < 107.0 {
        107.0
    } else if x < 108.0 {
        108.0
    } else if x < 109.0 {
        109.0
    } else if x < 110.0 {
        110.0
    } else if x < 111.0 {
        111.0
    } else if x < 112.0 {
        112.0
    } else if x < 113.0 {
        113.0
    } else if x < 114.0 {
        114.0
    } else if x < 115.0 {
        115.0
    } else if x < 116.0 {
        116.0
    } else if x < 117.0 {
        117.0
    } else if x < 118.0 {
        118.0
    } else if x < 119.0 {
        119.0
    } else if x < 120.0 {
        120.0
    } else if x < 121.0 {
        121.0
    } else if x < 122.0 {
        122.0
    } else if x < 123.0 {
        123.0
    } else if x < 124.0 {
        124.0
    } else if x < 125.0 {
        125.0
    } else if x < 126.0 {
        126.0
    } else if x < 127.0 {
        127.0
    } else if x < 128.0 {
        128.0
    } else if x < 129.0 {
        129.0
    } else if x < 130.0 {
        130.0
    } else if x < 131.0 {
        131.0
    } else if x < 132.0 {
        132.0
    } else if x < 133.0 {
        133.0
    } else if x < 134.0 {
        134.0
    } else if x < 135.0 {
        135.0
    } else if x < 136.0 {
        136.0
    } else if x < 137.0 {
        137.0
    } else if x < 138.0 {
        138.0
    } else if x < 139.0 {
        139.0
    } else if x < 140.0 {
        140.0
    } else if x < 141.0 {
        141.0
    } else if x < 142.0 {
        142.0
    } else if x < 143.0 {
        143.0
    } else if x < 144.0 {
        144.0
    } else if x < 145.0 {
        145.0
    } else if x < 146.0 {
        146.0
    } else if x < 147.0 {
        147.0
    } else if x < 148.0 {
        148.0
    } else if x < 149.0 {
        149.0
    } else if x < 150.0 {
        150.0
    } else if x < 151.0 {
        151.0
    } else if x < 152.0 {
        152.0
    } else if x < 153.0 {
        153.0
    } else if x < 154.0 {
        154.0
    } else if x < 155.0 {
        155.0
    } else if x < 156.0 {
        156.0
    } else if x < 157.0 {
        157.0
    } else if x < 158.0 {
        158.0
    } else if x < 159.0 {
        159.0
    } else if x < 160.0 {
        160.0
    } else if x < 161.0 {
        161.0
    } else if x < 162.0 {
        162.0
    } else if x < 163.0 {
        163.0
    } else if x < 164.0 {
        164.0
    } else if x < 165.0 {
        165.0
    } else if x < 166.0 {
        166.0
    } else if x < 167.0 {
        167.0
    } else if x < 168.0 {
        168.0
    } else if x < 169.0 {
        169.0
    } else if x < 170.0 {
        170.0
    } else if x < 171.0 {
        171.0
    } else if x < 172.0 {
        172.0
    } else if x < 173.0 {
        173.0
    } else if x < 174.0 {
        174.0
    } else if x < 175.0 {
        175.0
    } else if x < 176.0 {
        176.0
    } else if x < 177.0 {
        177.0
    } else if x < 178.0 {
        178.0
    } else if x < 179.0 {
        179.0
    } else if x < 180.0 {
        180.0
    } else if x < 181.0 {
        181.0
    } else if x < 182.0 {
        182.0
    } else if x < 183.0 {
        183.0
    } else if x < 184.0 {
        184.0
    } else if x < 185.0 {
        185.0
    } else if x < 186.0 {
        186.0
    } else if x < 187.0 {
        187.0
    } else if x < 188.0 {
        188.0
    } else if x < 189.0 {
        189.0
    } else if x < 190.0 {
        190.0
    } else if x < 191.0 {
        191.0
    } else if x < 192.0 {
        192.0
    } else if x < 193.0 {
        193.0
    } else if x < 194.0 {
        194.0
    } else if x < 195.0 {
        195.0
    } else if x < 196.0 {
        196.0
    } else if x < 197.0 {
        197.0
    } else if x < 198.0 {
        198.0
    } else if x < 199.0 {
        199.0
    } else if x < 200.0 {
        200.0
    } else if x < 201.0 {
        201.0
    } else if x < 202.0 {
        202.0
    } else if x < 203.0 {
        203.0
    } else if x < 204.0 {
        204.0
    } else if x < 205.0 {
        205.0
    } else if x < 206.0 {
        206.0
    } else if x < 207.0 {
        207.0
    } else if x < 208.0 {
        208.0
    } else if x < 209.0 {
        209.0
    } else if x < 210.0 {
        210.0
    } else if x < 211.0 {
        211.0
    } else if x < 212.0 {
        212.0
    } else if x < 213.0 {
        213.0
    } else if x < 214.0 {
        214.0
    } else if x < 215.0 {
        215.0
    } else if x < 216.0 {
        216.0
    } else if x < 217.0 {
        217.0
    } else if x < 218.0 {
        218.0
    } else if x < 219.0 {
        219.0
    } else if x < 220.0 {
        220.0
    } else if x < 221.0 {
        221.0
    } else if x < 222.0 {
        222.0
    } else if x < 223.0 {
        223.0
    } else if x < 224.0 {
        224.0
    } else if x < 225.0 {
        225.0
    } else if x < 226.0 {
        226.0
    } else if x < 227.0 {
        227.0
    } else if x < 228.0 {
        228.0
    } else if x < 229.0 {
        229.0
    } else if x < 230.0 {
        230.0
    } else if x < 231.0 {
        231.0
    } else if x < 232.0 {
        232.0
    } else if x < 233.0 {
        233.0
    } else if x < 234.0 {
        234.0
    } else if x < 235.0 {
        235.0
    } else if x < 236.0 {
        236.0
    } else if x < 237.0 {
        237.0
    } else if x < 238.0 {
        238.0
    } else if x < 239.0 {
        239.0
    } else if x < 240.0 {
        240.0
    } else if x < 241.0 {
        241.0
    } else if x < 242.0 {
        242.0
    } else if x < 243.0 {
        243.0
    } else if x < 244.0 {
        244.0
    } else if x < 245.0 {
        245.0
    } else if x < 246.0 {
        246.0
    } else if x < 247.0 {
        247.0
    } else if x < 248.0 {
        248.0
    } else if x < 249.0 {
        249.0
    } else if x < 250.0 {
        250.0
    } else if x < 251.0 {
        251.0
    } else if x < 252.0 {
        252.0
    } else if x < 253.0 {
        253.0
    } else if x < 254.0 {
        254.0
    } else if x < 255.0 {
        255.0
    } else if x < 256.0 {
        256.0
    } else if x < 257.0 {
        257.0
    } else if x < 258.0 {
        258.0
    } else if x < 259.0 {
        259.0
    } else if x < 260.0 {
        260.0
    } else if x < 261.0 {
        261.0
    } else if x < 262.0 {
        262.0
    } else if x < 263.0 {
        263.0
    } else if x < 264.0 {
        264.0
    } else if x < 265.0 {
        265.0
    } else if x < 266.0 {
        266.0
    } else if x < 267.0 {
        267.0
    } else if x < 268.0 {
        268.0
    } else if x < 269.0 {
        269.0
    } else if x < 270.0 {
        270.0
    } else if x < 271.0 {
        271.0
    } else if x < 272.0 {
        272.0
    } else if x < 273.0 {
        273.0
    } else if x < 274.0 {
        274.0
    } else if x < 275.0 {
        275.0
    } else if x < 276.0 {
        276.0
    } else if x < 277.0 {
        277.0
    } else if x < 278.0 {
        278.0
    } else if x < 279.0 {
        279.0
    } else if x < 280.0 {
        280.0
    } else if x < 281.0 {
        281.0
    } else if x < 282.0 {
        282.0
    } else if x < 283.0 {
        283.0
    } else if x < 284.0 {
        284.0
    } else if x < 285.0 {
        285.0
    } else if x < 286.0 {
        286.0
    } else if x < 287.0 {
        287.0
    } else if x < 288.0 {
        288.0
    } else if x < 289.0 {
        289.0
    } else if x < 290.0 {
        290.0
    } else if x < 291.0 {
        291.0
    } else if x < 292.0 {
        292.0
    } else if x < 293.0 {
        293.0
    } else if x < 294.0 {
        294.0
    } else if x < 295.0 {
        295.0
    } else if x < 296.0 {
        296.0
    } else if x < 297.0 {
        297.0
    } else if x < 298.0 {
        298.0
    } else if x < 299.0 {
        299.0
    } else {
        -1.0
    }
}

#[test]
fn a_300_branch_else_if_chain_builds_and_runs_in_every_form() {
    let module = long_chain::try_module().expect("the chain builds and validates");
    // Every branch is in the IR: 300 comparisons.
    let comparisons = module
        .functions
        .iter()
        .flat_map(|(_, f)| f.expressions.iter())
        .filter(|(_, e)| {
            matches!(
                e,
                toon_core::naga::Expression::Binary {
                    op: toon_core::naga::BinaryOperator::Less,
                    ..
                }
            )
        })
        .count();
    assert_eq!(comparisons, 300);
    for x in [-0.5f32, 0.5, 150.5, 298.5, 299.5, 1000.0] {
        let expected = if x < 0.0 {
            0.0
        } else if x < 299.0 {
            x.floor() + 1.0
        } else {
            -1.0
        };
        assert_eq!(long_chain(x), expected, "{x}");
        assert_eq!(
            long_chain::quad(F32x4::splat(x)).lane(0),
            expected,
            "quad at {x}"
        );
        assert_eq!(
            long_chain::pair(F32x8::splat(x)).lane(7),
            expected,
            "pair at {x}"
        );
    }
}
