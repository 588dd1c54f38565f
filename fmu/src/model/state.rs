//! The resumable state of a simulation (the FMU state) and its versioned byte format.
//!
//! Format, all little-endian: magic `b"V5DS"`, `u32` version, `u32` payload length, the
//! payload, then the FNV-1a 64 hash of the payload. The payload holds the parameters
//! (the 27 reals in [`Parameters::real_fields`] order, `u32` road type, `i32` seed,
//! since version 3 `u32` `iso_weighting` as 0 or 1), then the times, the grid index, the
//! states, the road inputs and the aggregate accumulators, then (since version 2) the
//! W_k filter states at the grid point and at the current time and the accumulators of
//! the measures. Reading checks every part and never panics; older versions are refused
//! with a message (a state is resumed by the FMU build that wrote it).

use super::aggregates::{Aggregates, SIGNALS};
use super::dynamics::{INPUTS, RoadInput, STATES, State};
use super::measures::Measures;
use super::params::REAL_FIELD_COUNT;
use super::weighting::{FILTER_STATES, FilterState};
use super::{ModelError, Parameters, RoadType};

const MAGIC: &[u8; 4] = b"V5DS";
/// Version 2 added the W_k filter states and the measures' accumulators, version 3 the
/// `iso_weighting` switch.
const VERSION: u32 = 3;
const HEADER_LEN: usize = 12;
const CHECKSUM_LEN: usize = 8;
/// The measures: three weighted-acceleration sums, two tyre sums of squares, two tyre
/// peaks (f64), two lift-off counts (u64).
const MEASURES_LEN: usize = (3 + 2 + 2) * 8 + 2 * 8;
const PAYLOAD_LEN: usize = REAL_FIELD_COUNT * 8
    + 4
    + 4
    + 4
    + 3 * 8
    + 2 * (STATES + INPUTS) * 8
    + (2 * SIGNALS + 2) * 8
    + 8
    + 2 * FILTER_STATES * 8
    + MEASURES_LEN;

/// Everything needed to resume a simulation bit for bit, including the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SimState {
    pub(crate) params: Parameters,
    pub(crate) start_time: f64,
    /// The master's time: the start time plus the sum of the communication steps.
    pub(crate) time: f64,
    /// Index of the last grid point at or before `time`.
    pub(crate) grid_index: u64,
    /// The recurrence's coordinates at that grid point: the state itself in the dense
    /// form, modal coordinates of the shifted state in the modal form (both are fixed
    /// functions of the parameters, so a state resumes in any simulator).
    pub(crate) grid_state: State,
    pub(crate) grid_input: RoadInput,
    /// The state and road input at `time` (equal to the grid ones on a grid point).
    pub(crate) current_state: State,
    pub(crate) current_input: RoadInput,
    pub(crate) aggregates: Aggregates,
    /// The W_k filter's coordinates at the grid point (in the decoupled form of
    /// `weighting`, its own modal coordinates shifted by the vehicle's; the physical
    /// filter state otherwise; both fixed functions of the parameters) and its physical
    /// state at `time`.
    pub(crate) grid_filter: FilterState,
    pub(crate) current_filter: FilterState,
    /// The accumulators of the measures, over the same samples as `aggregates`.
    pub(crate) measures: Measures,
}

fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn corrupt(what: &str) -> ModelError {
    ModelError(format!(
        "the FMU state bytes are not a valid Vehicle5Dof state ({what}); pass bytes produced by \
         the serialisation of this FMU version, unmodified"
    ))
}

/// Reads the payload front to back; every read checks the remaining length.
struct PayloadReader<'a> {
    rest: &'a [u8],
}

impl PayloadReader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], ModelError> {
        let (head, rest) = self
            .rest
            .split_first_chunk::<N>()
            .ok_or_else(|| corrupt("payload too short"))?;
        self.rest = rest;
        Ok(*head)
    }

    fn real(&mut self, name: &str) -> Result<f64, ModelError> {
        let value = f64::from_le_bytes(self.take()?);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(corrupt(&format!("{name} is not finite")))
        }
    }

    fn reals<const N: usize>(&mut self, name: &str) -> Result<[f64; N], ModelError> {
        let mut values = [0.0; N];
        for value in &mut values {
            *value = self.real(name)?;
        }
        Ok(values)
    }

    fn u64(&mut self) -> Result<u64, ModelError> {
        Ok(u64::from_le_bytes(self.take()?))
    }
}

fn road_type_from(code: u32) -> Result<RoadType, ModelError> {
    match code {
        0 => Ok(RoadType::Random),
        1 => Ok(RoadType::DoubleBump),
        2 => Ok(RoadType::External),
        other => Err(corrupt(&format!("road type {other} is not 0, 1 or 2"))),
    }
}

impl SimState {
    /// Versioned little-endian byte format (magic, version, length-checked payload,
    /// checksum).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut payload = Vec::with_capacity(PAYLOAD_LEN);
        let reals = |values: &[f64], payload: &mut Vec<u8>| {
            for v in values {
                payload.extend_from_slice(&v.to_le_bytes());
            }
        };
        let fields = self.params.real_fields().map(|(_, v)| v);
        reals(&fields, &mut payload);
        payload.extend_from_slice(&(self.params.road_type as u32).to_le_bytes());
        payload.extend_from_slice(&self.params.road_seed.to_le_bytes());
        payload.extend_from_slice(&u32::from(self.params.iso_weighting).to_le_bytes());
        reals(&[self.start_time, self.time], &mut payload);
        payload.extend_from_slice(&self.grid_index.to_le_bytes());
        reals(&self.grid_state, &mut payload);
        reals(&self.grid_input, &mut payload);
        reals(&self.current_state, &mut payload);
        reals(&self.current_input, &mut payload);
        let agg = &self.aggregates;
        reals(&agg.peak, &mut payload);
        reals(&agg.sum_of_squares, &mut payload);
        reals(&[agg.min_acc_seat, agg.max_acc_seat], &mut payload);
        payload.extend_from_slice(&agg.samples.to_le_bytes());
        reals(&self.grid_filter, &mut payload);
        reals(&self.current_filter, &mut payload);
        let m = &self.measures;
        reals(
            &[
                m.weighted_sum_of_squares,
                m.weighted_sum_of_fourth_powers,
                m.weighted_peak,
            ],
            &mut payload,
        );
        reals(&m.tyre_sum_of_squares, &mut payload);
        reals(&m.tyre_peak, &mut payload);
        for count in m.lift_off_samples {
            payload.extend_from_slice(&count.to_le_bytes());
        }

        let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len() + CHECKSUM_LEN);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes.extend_from_slice(&fnv1a_64(&payload).to_le_bytes());
        bytes
    }

    /// Rejects a wrong magic, version, length or checksum, non-finite values and
    /// inconsistent contents, with a message.
    pub fn from_bytes(bytes: &[u8]) -> Result<SimState, ModelError> {
        let (header, rest) = bytes
            .split_first_chunk::<HEADER_LEN>()
            .ok_or_else(|| corrupt("shorter than the header"))?;
        if &header[..4] != MAGIC {
            return Err(corrupt("wrong magic, expected \"V5DS\""));
        }
        let version = u32::from_le_bytes([header[4], header[5], header[6], header[7]]);
        if version != VERSION {
            return Err(corrupt(&format!(
                "format version {version}, this FMU reads version {VERSION}"
            )));
        }
        let length = u32::from_le_bytes([header[8], header[9], header[10], header[11]]) as usize;
        if length != PAYLOAD_LEN || rest.len() != PAYLOAD_LEN + CHECKSUM_LEN {
            return Err(corrupt(&format!(
                "payload length {length} in a buffer of {} bytes, expected {PAYLOAD_LEN} + {CHECKSUM_LEN}",
                rest.len()
            )));
        }
        let (payload, checksum) = rest.split_at(PAYLOAD_LEN);
        let mut stored = [0u8; CHECKSUM_LEN];
        stored.copy_from_slice(checksum);
        if u64::from_le_bytes(stored) != fnv1a_64(payload) {
            return Err(corrupt(
                "checksum mismatch: the bytes were altered or truncated",
            ));
        }
        let state = Self::read_payload(&mut PayloadReader { rest: payload })?;
        state.check()?;
        Ok(state)
    }

    fn read_payload(r: &mut PayloadReader) -> Result<SimState, ModelError> {
        let fields: [f64; REAL_FIELD_COUNT] = r.reals("a parameter")?;
        let road_type = road_type_from(u32::from_le_bytes(r.take()?))?;
        let road_seed = i32::from_le_bytes(r.take()?);
        let iso_weighting = match u32::from_le_bytes(r.take()?) {
            0 => false,
            1 => true,
            other => return Err(corrupt(&format!("iso_weighting {other} is not 0 or 1"))),
        };
        let params = Parameters::from_real_fields(&fields, (road_type, road_seed, iso_weighting));
        let [start_time, time] = r.reals("a time")?;
        let grid_index = r.u64()?;
        let grid_state = r.reals("the grid state")?;
        let grid_input = r.reals("the grid road input")?;
        let current_state = r.reals("the current state")?;
        let current_input = r.reals("the current road input")?;
        let peak = r.reals("a peak")?;
        let sum_of_squares = r.reals("a sum of squares")?;
        let [min_acc_seat, max_acc_seat] = r.reals("an acc_seat extreme")?;
        let samples = r.u64()?;
        let grid_filter = r.reals("the grid filter state")?;
        let current_filter = r.reals("the current filter state")?;
        let [
            weighted_sum_of_squares,
            weighted_sum_of_fourth_powers,
            weighted_peak,
        ] = r.reals("a weighted-acceleration accumulator")?;
        let tyre_sum_of_squares = r.reals("a tyre-force sum of squares")?;
        let tyre_peak = r.reals("a tyre-force peak")?;
        let lift_off_samples = [r.u64()?, r.u64()?];
        let measures = Measures {
            weighted_sum_of_squares,
            weighted_sum_of_fourth_powers,
            weighted_peak,
            tyre_sum_of_squares,
            tyre_peak,
            lift_off_samples,
        };
        let aggregates = Aggregates {
            peak,
            sum_of_squares,
            min_acc_seat,
            max_acc_seat,
            samples,
        };
        Ok(SimState {
            params,
            start_time,
            time,
            grid_index,
            grid_state,
            grid_input,
            current_state,
            current_input,
            aggregates,
            grid_filter,
            current_filter,
            measures,
        })
    }

    /// The consistency a state must have to be resumed: valid parameters, the time at or
    /// after the start, one aggregate sample per grid point.
    pub(crate) fn check(&self) -> Result<(), ModelError> {
        self.params.validate()?;
        if !(self.start_time.is_finite() && self.time >= self.start_time) {
            return Err(corrupt("time before the start time"));
        }
        // checked: a corrupt grid index of u64::MAX must be refused, not overflow.
        if self.grid_index.checked_add(1) != Some(self.aggregates.samples) {
            return Err(corrupt(
                "aggregate sample count does not match the grid index",
            ));
        }
        let agg = &self.aggregates;
        if agg.peak.iter().chain(&agg.sum_of_squares).any(|&v| v < 0.0)
            || agg.min_acc_seat > agg.max_acc_seat
        {
            return Err(corrupt(
                "negative peak or sum of squares, or min_acc_seat > max_acc_seat",
            ));
        }
        let m = &self.measures;
        let accumulators = [
            m.weighted_sum_of_squares,
            m.weighted_sum_of_fourth_powers,
            m.weighted_peak,
        ];
        if accumulators
            .iter()
            .chain(&m.tyre_sum_of_squares)
            .chain(&m.tyre_peak)
            .any(|&v| v < 0.0)
        {
            return Err(corrupt(
                "negative weighted-acceleration or tyre-force accumulator",
            ));
        }
        if m.lift_off_samples.iter().any(|&count| count > agg.samples) {
            return Err(corrupt("more lift-off samples than samples"));
        }
        let filter_at_rest = self
            .grid_filter
            .iter()
            .chain(&self.current_filter)
            .chain(&accumulators)
            .all(|&v| v == 0.0);
        if !self.params.iso_weighting && !filter_at_rest {
            return Err(corrupt(
                "W_k filter states or accumulators with iso_weighting off",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_state() -> SimState {
        let x: State = std::array::from_fn(|i| 0.001 * i as f64 - 0.004);
        SimState {
            params: Parameters {
                road_seed: -3,
                road_type: RoadType::DoubleBump,
                ..Parameters::default()
            },
            start_time: 0.5,
            time: 0.75,
            grid_index: 250,
            grid_state: x,
            grid_input: [0.01, -0.02],
            current_state: x.map(|v| 2.0 * v),
            current_input: [0.03, 0.0],
            aggregates: Aggregates {
                peak: [1.0, 2.0, 3.0, 4.0, 5.0],
                sum_of_squares: [6.0, 7.0, 8.0, 9.0, 10.0],
                min_acc_seat: -1.0,
                max_acc_seat: 0.5,
                samples: 251,
            },
            grid_filter: std::array::from_fn(|i| 0.01 * i as f64 - 0.03),
            current_filter: std::array::from_fn(|i| -0.02 * i as f64 + 0.05),
            measures: Measures {
                weighted_sum_of_squares: 11.0,
                weighted_sum_of_fourth_powers: 12.0,
                weighted_peak: 13.0,
                tyre_sum_of_squares: [14.0, 15.0],
                tyre_peak: [16.0, 17.0],
                lift_off_samples: [3, 250],
            },
        }
    }

    #[test]
    fn bytes_round_trip() {
        let state = sample_state();
        let bytes = state.to_bytes();
        assert_eq!(bytes.len(), HEADER_LEN + PAYLOAD_LEN + CHECKSUM_LEN);
        assert_eq!(SimState::from_bytes(&bytes), Ok(state));
    }

    #[test]
    fn the_weighting_switch_round_trips_and_version_2_is_refused() {
        let mut state = sample_state();
        state.params.iso_weighting = false;
        state.grid_filter = [0.0; FILTER_STATES];
        state.current_filter = [0.0; FILTER_STATES];
        let m = &mut state.measures;
        (m.weighted_sum_of_squares, m.weighted_sum_of_fourth_powers) = (0.0, 0.0);
        m.weighted_peak = 0.0;
        let bytes = state.to_bytes();
        assert_eq!(SimState::from_bytes(&bytes), Ok(state));
        let mut version_2 = bytes;
        version_2[4] = 2;
        let message = SimState::from_bytes(&version_2).unwrap_err().0;
        assert!(
            message.contains("format version 2, this FMU reads version 3"),
            "{message}"
        );
    }

    #[test]
    fn wrong_header_and_altered_bytes_are_rejected_with_a_reason() {
        let bytes = sample_state().to_bytes();
        let mut wrong_magic = bytes.clone();
        wrong_magic[0] = b'X';
        assert!(
            SimState::from_bytes(&wrong_magic)
                .unwrap_err()
                .0
                .contains("magic")
        );
        let mut wrong_version = bytes.clone();
        wrong_version[4] = 9;
        assert!(
            SimState::from_bytes(&wrong_version)
                .unwrap_err()
                .0
                .contains("version")
        );
        assert!(
            SimState::from_bytes(&bytes[..bytes.len() - 1])
                .unwrap_err()
                .0
                .contains("length")
        );
        let mut flipped = bytes.clone();
        flipped[HEADER_LEN + 17] ^= 0x10;
        assert!(
            SimState::from_bytes(&flipped)
                .unwrap_err()
                .0
                .contains("checksum")
        );
    }

    /// Writes a state whose contents are wrong but whose envelope is right.
    fn with_valid_envelope(state: &SimState, spoil: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
        let mut bytes = state.to_bytes();
        let mut payload = bytes[HEADER_LEN..HEADER_LEN + PAYLOAD_LEN].to_vec();
        spoil(&mut payload);
        bytes.truncate(HEADER_LEN);
        bytes.extend_from_slice(&payload);
        bytes.extend_from_slice(&fnv1a_64(&payload).to_le_bytes());
        bytes
    }

    #[test]
    fn non_finite_and_inconsistent_contents_are_rejected() {
        let state = sample_state();
        let nan = with_valid_envelope(&state, |p| p[..8].copy_from_slice(&f64::NAN.to_le_bytes()));
        assert!(
            SimState::from_bytes(&nan)
                .unwrap_err()
                .0
                .contains("not finite")
        );
        let road_at = REAL_FIELD_COUNT * 8;
        let bad_road = with_valid_envelope(&state, |p| p[road_at] = 7);
        assert!(
            SimState::from_bytes(&bad_road)
                .unwrap_err()
                .0
                .contains("road type")
        );
        let mut inconsistent = state.clone();
        inconsistent.aggregates.samples = 3;
        assert!(SimState::from_bytes(&inconsistent.to_bytes()).is_err());
        let mut too_many_lift_offs = state.clone();
        too_many_lift_offs.measures.lift_off_samples[1] = 252;
        assert!(
            SimState::from_bytes(&too_many_lift_offs.to_bytes())
                .unwrap_err()
                .0
                .contains("lift-off")
        );
        let mut negative_peak = state.clone();
        negative_peak.measures.tyre_peak[0] = -1.0;
        assert!(
            SimState::from_bytes(&negative_peak.to_bytes())
                .unwrap_err()
                .0
                .contains("tyre-force")
        );
        let switch_at = REAL_FIELD_COUNT * 8 + 8;
        let bad_switch = with_valid_envelope(&state, |p| p[switch_at] = 2);
        assert!(
            SimState::from_bytes(&bad_switch)
                .unwrap_err()
                .0
                .contains("iso_weighting 2 is not 0 or 1")
        );
        let mut filter_left_on = state.clone();
        filter_left_on.params.iso_weighting = false;
        assert!(
            SimState::from_bytes(&filter_left_on.to_bytes())
                .unwrap_err()
                .0
                .contains("iso_weighting off")
        );
        let mut negative_mass = state;
        negative_mass.params.m_s = -1.0;
        assert!(
            SimState::from_bytes(&negative_mass.to_bytes())
                .unwrap_err()
                .0
                .contains("m_s")
        );
    }

    #[test]
    fn random_and_truncated_bytes_never_panic() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::from_seed([7; 32]);
        let valid = sample_state().to_bytes();
        for trial in 0..2000 {
            let mut bytes = if trial % 2 == 0 {
                valid[..rng.random_range(0..=valid.len())].to_vec()
            } else {
                (0..rng.random_range(0..900))
                    .map(|_| rng.random())
                    .collect()
            };
            if trial % 3 == 0 && !bytes.is_empty() {
                let at = rng.random_range(0..bytes.len());
                bytes[at] = rng.random();
            }
            let parsed = SimState::from_bytes(&bytes);
            if bytes != valid {
                assert!(parsed.is_err(), "trial {trial} accepted altered bytes");
            }
        }
    }
}
