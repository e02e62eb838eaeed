//! The host and the emulator end to end, on a real pseudo-terminal pair: what `pamkit run
//! --port <pty>` does against `pamkit rig emulate`.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use pamkit::model::Robot;
use pamkit::sim::outputs::{Column, trajectory_table};
use pamkit::sim::{PreparedJump, Scenario, SimWorkspace, prepare, simulate};
use pamkit_firmware::{Config, State};
use pamkit_rig::emulator::Emulator;
use pamkit_rig::plant::{Plant, SensorModel};
use pamkit_rig::{ChannelMap, RigError, RunStatus, Session, schedule_events};
use pamkit_wire::{Event, FaultReason, NackReason, ValveState};
use serialport::{SerialPort, TTYPort};

fn default_job() -> PreparedJump {
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
}

/// An emulator serving on its own thread until stopped.
struct Rig {
    path: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Emulator>>,
}

impl Rig {
    fn start(sensors: SensorModel) -> Rig {
        Rig::start_at(sensors, None)
    }

    /// An emulator whose line carries `baud` bits/s (`None`: unlimited).
    fn start_at(sensors: SensorModel, baud: Option<u32>) -> Rig {
        let (mut master, slave) = TTYPort::pair().unwrap();
        master.set_timeout(Duration::from_millis(1)).unwrap();
        let path = slave.name().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            let mut em = Emulator::new(Config::new(4), Plant::new(default_job(), sensors).unwrap()).with_baud(baud);
            em.serve(&mut master, &|| flag.load(Ordering::SeqCst), false, &mut |_| {})
                .unwrap();
            drop(slave);
            em
        });
        Rig {
            path,
            stop,
            thread: Some(thread),
        }
    }

    fn host(&self) -> Session<Box<dyn SerialPort>> {
        let port = serialport::new(&self.path, 115_200)
            .timeout(Duration::from_millis(10))
            .open()
            .unwrap();
        Session::new(port, self.path.clone())
    }

    /// A session that has said hello, uploaded `events` and armed at 100 Hz, unfiltered.
    fn armed(&self, events: &[Event]) -> (Session<Box<dyn SerialPort>>, pamkit_rig::ControllerInfo) {
        let mut host = self.host();
        let info = host.hello().unwrap();
        host.upload(events).unwrap();
        host.arm(100, false).unwrap();
        (host, info)
    }

    fn finish(mut self) -> Emulator {
        self.stop.store(true, Ordering::SeqCst);
        self.thread.take().unwrap().join().unwrap()
    }
}

fn exact() -> SensorModel {
    SensorModel {
        noise_pa: 0.0,
        ..SensorModel::default()
    }
}

#[test]
fn the_log_is_the_simulated_jump_sampled_on_the_controller_clock() {
    let rig = Rig::start(exact());
    let job = default_job();
    let events = schedule_events(&job.robot).unwrap();
    let mut host = rig.host();
    let info = host.hello().unwrap();
    assert_eq!((info.valves, info.sensors), (4, 5));
    host.upload(&events).unwrap();
    host.arm(100, false).unwrap();
    let rec = host.fire(info, 100, 100_000, &|| false, &mut |_| {}).unwrap();
    let em = rig.finish();
    // 100 ms delay + 150 ms schedule + 500 ms tail at 100 Hz, from the fire command on.
    assert_eq!(
        rec.status,
        RunStatus::Done {
            samples: 76,
            dropped: 0
        }
    );
    assert_eq!(rec.samples.len(), 76);
    assert_eq!(em.state(), State::Done);
    let t0 = rec.t0_us.unwrap();

    // The same jump simulated directly.
    let mut sw = SimWorkspace::new(&job.robot);
    let res = simulate(&job, &mut sw, true).unwrap();
    let obs = pamkit_outputs::observations(&job, &res).unwrap();
    let table = trajectory_table(&job.robot, &obs);
    let col = |name: &str| match table.iter().find(|(n, _)| n == name) {
        Some((_, Column::Numbers(v))) => v.clone(),
        _ => panic!("{name}"),
    };
    let time = col("time_s");
    let map = ChannelMap::of(&job.robot);
    let sim: Vec<Vec<f64>> = map.pressure_columns().iter().map(|c| col(c)).collect();
    let interp = |s: usize, t: f64| {
        let k = time.partition_point(|&x| x <= t).clamp(1, time.len() - 1);
        let w = ((t - time[k - 1]) / (time[k] - time[k - 1])).clamp(0.0, 1.0);
        sim[s][k - 1] + w * (sim[s][k] - sim[s][k - 1])
    };
    let (header, rows) = rec.log_table(&map);
    assert_eq!(header[1..6], map.pressure_columns()[..]);
    let lsb_kpa = 1.25 * SensorModel::default().full_scale_pa / 16383.0 * 1e-3;
    let end_us = u64::from(events.iter().map(|e| e.t_us).max().unwrap()) + 500_000;
    let mut compared = 0;
    for (s, row) in rec.samples.iter().zip(&rows) {
        let t = row[0];
        assert_eq!(
            (s.t_us - (t0 - 100_000)) % 10_000,
            0,
            "samples on the 10 ms grid from fire"
        );
        // Before time zero every muscle is vented at 0 kPa and the tank full; during the
        // simulated jump the log is the simulation within half an ADC step.
        for k in 0..5 {
            let expect = if t < 0.0 {
                sim[k][0]
            } else if t <= time[time.len() - 1] {
                interp(k, t)
            } else {
                continue;
            };
            assert!(
                (row[1 + k] - expect).abs() <= lsb_kpa / 2.0 + 1e-3,
                "{} at {t} s: logged {} simulated {expect}",
                header[1 + k],
                row[1 + k]
            );
            compared += 1;
        }
        // Valve states: vented before time zero, inflating until 150 ms, then sealed; the run's
        // end (500 ms after the last event) vents.
        let want = if t < 0.0 || s.t_us >= t0 + end_us {
            ValveState::Vent
        } else if t < 0.150 {
            ValveState::Inflate
        } else {
            ValveState::Seal
        };
        for c in 0..4 {
            assert_eq!(ValveState::unpack(s.valves, c), Some(want), "channel {c} at {t} s");
        }
    }
    assert!(compared > 5 * 50, "{compared}");
    // The muscles really inflate: the knee reaches hundreds of kPa.
    let peak = rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!(peak > 200.0, "{peak}");
}

#[test]
fn a_host_that_stops_its_heartbeats_gets_its_muscles_vented() {
    let rig = Rig::start(exact());
    let events = schedule_events(&default_job().robot).unwrap();
    let (mut host, info) = rig.armed(&events);
    let mut stalled = false;
    let rec = host
        .fire(info, 100, 0, &|| false, &mut |p| {
            if p.samples >= 5 && !stalled {
                stalled = true;
                std::thread::sleep(Duration::from_millis(400));
            }
        })
        .unwrap();
    assert_eq!(rec.status, RunStatus::Fault(FaultReason::HeartbeatLost));
    let em = rig.finish();
    assert_eq!(em.state(), State::Fault);
    // Samples stop at the fault, 250 ms after the last frame, long before the run's end.
    let last = rec.samples.last().unwrap().t_us - rec.t0_us.unwrap();
    assert!(last < 400_000, "{last} µs");
}

#[test]
fn ctrl_c_aborts_and_a_dead_controller_is_a_lost_link() {
    let rig = Rig::start(exact());
    let events = schedule_events(&default_job().robot).unwrap();
    let (mut host, info) = rig.armed(&events);
    let count = std::cell::Cell::new(0);
    let rec = host
        .fire(info, 100, 0, &|| count.get() >= 10, &mut |p| count.set(p.samples))
        .unwrap();
    assert_eq!(rec.status, RunStatus::Aborted);
    assert_eq!(rig.finish().state(), State::Fault);

    let rig = Rig::start(exact());
    let (mut host, info) = rig.armed(&events);
    let stop = Arc::clone(&rig.stop);
    let started = std::time::Instant::now();
    let rec = host
        .fire(info, 100, 0, &|| false, &mut |p| {
            if p.samples == 10 {
                stop.store(true, Ordering::SeqCst);
            }
        })
        .unwrap();
    // The emulator's end closes its side of the pseudo-terminal: the next heartbeat fails, or
    // the silence runs past 500 ms.
    let RunStatus::LostLink { silent_ms, error } = &rec.status else {
        panic!("{:?}", rec.status);
    };
    assert!(
        error.is_some() || (500..2000).contains(silent_ms),
        "{silent_ms} ms, {error:?}"
    );
    assert!(started.elapsed() < Duration::from_secs(3));
    rig.finish();
}

#[test]
fn the_controller_s_refusals_reach_the_host_in_words() {
    let rig = Rig::start(exact());
    let mut host = rig.host();
    host.hello().unwrap();
    let bad = [
        Event {
            t_us: 0,
            channel: 0,
            state: ValveState::Inflate,
        },
        Event {
            t_us: 10,
            channel: 6,
            state: ValveState::Inflate,
        },
    ];
    host.upload(&bad).unwrap();
    let err = host.arm(100, true).unwrap_err();
    assert!(
        matches!(
            err,
            RigError::Refused {
                reason: NackReason::UnknownChannel { index: 1, channel: 6 },
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("valve channel 6"), "{err}");
    let err = host.arm(100, true).unwrap_err();
    assert!(
        err.to_string()
            .contains("not allowed in the controller's current state")
            || err.to_string().contains("channel 6"),
        "{err}"
    );
    rig.finish();
}

/// A port that corrupts one byte of every `every`-th frame written, and of the `read_at`-th
/// read: line noise in both directions.
struct Noisy<P> {
    inner: P,
    writes: usize,
    every: usize,
    reads: usize,
    read_at: Vec<usize>,
}

impl<P: std::io::Read> std::io::Read for Noisy<P> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 2 {
            self.reads += 1;
            if self.read_at.contains(&self.reads) {
                buf[n / 2] ^= 0x5A;
            }
        }
        Ok(n)
    }
}

impl<P: std::io::Write> std::io::Write for Noisy<P> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writes += 1;
        if self.writes.is_multiple_of(self.every) && buf.len() > 3 {
            let mut bad = buf.to_vec();
            bad[1] ^= 0x21;
            self.inner.write_all(&bad)?;
            return Ok(buf.len());
        }
        self.inner.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[test]
fn a_thousand_schedule_round_trips_over_a_noisy_line_all_arrive_intact() {
    let rig = Rig::start(exact());
    let port = serialport::new(&rig.path, 115_200)
        .timeout(Duration::from_millis(10))
        .open()
        .unwrap();
    let noisy = Noisy {
        inner: port,
        writes: 0,
        every: 7,
        reads: 0,
        read_at: vec![100, 900, 2500],
    };
    let mut host = Session::new(noisy, rig.path.clone());
    host.hello().unwrap();
    for k in 0..1000u32 {
        // A different schedule each time: the controller's CRC-32 check at Arm proves it
        // arrived intact.
        let events: Vec<Event> = (0..(1 + k % 12))
            .map(|i| Event {
                t_us: i * 1000 + k,
                channel: (i % 4) as u8,
                state: if i % 2 == 0 {
                    ValveState::Inflate
                } else {
                    ValveState::Seal
                },
            })
            .collect();
        host.upload(&events).unwrap_or_else(|e| panic!("round trip {k}: {e}"));
        host.arm(100, true).unwrap_or_else(|e| panic!("round trip {k}: {e}"));
        host.hello().unwrap_or_else(|e| panic!("round trip {k}: {e}"));
    }
    // Every seventh frame written was corrupted and resent; the corrupted reads cost a frame
    // from the controller, seen by its sequence numbers or its CRC.
    assert!(host.link.retries > 300, "{:?}", host.link);
    assert!(host.link.bad_frames + host.link.frames_lost >= 1, "{:?}", host.link);
    rig.finish();
}

#[test]
fn firing_unarmed_is_refused_an_over_pressure_vents_and_valves_switch_on_the_tick() {
    let rig = Rig::start(exact());
    let events = schedule_events(&default_job().robot).unwrap();
    let mut host = rig.host();
    let info = host.hello().unwrap();
    host.upload(&events).unwrap();
    let err = host.fire(info, 100, 0, &|| false, &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            err,
            RigError::Refused {
                reason: NackReason::State,
                ..
            }
        ),
        "{err:?}"
    );
    host.arm(100, false).unwrap();
    let rec = host.fire(info, 100, 20_000, &|| false, &mut |_| {}).unwrap();
    assert!(
        matches!(rec.status, RunStatus::Done { dropped: 0, .. }),
        "{:?}",
        rec.status
    );
    assert_eq!(
        (rec.link.bad_frames, rec.link.frames_lost, rec.link.retries),
        (0, 0, 0),
        "a clean line"
    );
    // The host heard every switch with its MCU time.
    let told: Vec<(u64, u8, ValveState)> = rec
        .switches
        .iter()
        .map(|s| (s.t_us, s.channel, s.state))
        .filter(|s| s.2 != ValveState::Vent)
        .collect();
    let em = rig.finish();
    // On the emulator's clock every valve switched exactly at t0 + its time (0 ticks off).
    let t0 = rec.t0_us.unwrap();
    let scheduled: Vec<(u64, u8, ValveState)> = events
        .iter()
        .map(|e| (t0 + u64::from(e.t_us), e.channel, e.state))
        .collect();
    let during: Vec<(u64, u8, ValveState)> = em
        .switches
        .iter()
        .copied()
        .filter(|s| s.0 >= t0 && s.2 != ValveState::Vent)
        .collect();
    assert_eq!(during, scheduled);
    assert_eq!(told, scheduled);

    // A controller whose limit is below the tank's pressure vents as soon as it samples.
    let (mut master, slave) = TTYPort::pair().unwrap();
    master.set_timeout(Duration::from_millis(1)).unwrap();
    let path = slave.name().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let thread = std::thread::spawn(move || {
        let config = Config {
            pressure_limit_pa: 200_000,
            ..Config::new(4)
        };
        let mut em = Emulator::new(config, Plant::new(default_job(), exact()).unwrap());
        em.serve(&mut master, &|| flag.load(Ordering::SeqCst), false, &mut |_| {})
            .unwrap();
        drop(slave);
    });
    let port = serialport::new(&path, 115_200)
        .timeout(Duration::from_millis(10))
        .open()
        .unwrap();
    let mut host = Session::new(port, path);
    // The tank (about 448 kPa) is above the limit: the controller faults at its next sample
    // (every 10 ms when idle), after the Hello that reset it.
    host.hello().unwrap();
    let start = std::time::Instant::now();
    let Err(RigError::Fault { reason: fault }) =
        host.keep_alive_until(&mut || start.elapsed() > Duration::from_millis(200))
    else {
        panic!("no fault within 200 ms");
    };
    assert!(
        matches!(fault, FaultReason::OverPressure { sensor: 4, .. }),
        "{fault:?}"
    );
    stop.store(true, Ordering::SeqCst);
    thread.join().unwrap();
}

#[test]
fn at_115200_baud_100_hz_and_1_khz_both_arrive_without_a_dropped_sample() {
    let events = [
        Event {
            t_us: 0,
            channel: 0,
            state: ValveState::Inflate,
        },
        Event {
            t_us: 1_000_000,
            channel: 0,
            state: ValveState::Seal,
        },
    ];
    for hz in [100u16, 1000] {
        let rig = Rig::start_at(exact(), Some(115_200));
        let mut host = rig.host();
        let info = host.hello().unwrap();
        host.upload(&events).unwrap();
        host.arm(hz, true).unwrap();
        let rec = host.fire(info, hz, 0, &|| false, &mut |_| {}).unwrap();
        rig.finish();
        let RunStatus::Done { samples, dropped } = rec.status else {
            panic!("{:?}", rec.status);
        };
        // Every slot of the grid over 1 s of schedule and the 0.5 s tail is taken and sent.
        let period = 1_000_000 / u64::from(hz);
        let slots = 1_500_000 / period as u32 + 1;
        assert_eq!((samples, dropped), (slots, 0), "{hz} Hz");
        assert_eq!(rec.samples.len(), samples as usize, "every sample taken arrived");
        assert!(
            rec.samples.windows(2).all(|w| w[1].t_us - w[0].t_us == period),
            "{hz} Hz: a gap"
        );
        assert_eq!(rec.link.frames_lost, 0);
        // Blocks of 16 samples of 5 sensors in 155-byte frames: 84 % of the line at 1 kHz.
        let per_mcu_second = rec.run_bytes as f64 / (1.5 + 0.001);
        let share = per_mcu_second * 10.0 / 115_200.0;
        let expect = if hz == 1000 { 0.84 } else { 0.13 };
        assert!(
            (share - expect).abs() < 0.03,
            "{hz} Hz: {:.1} % of the line",
            100.0 * share
        );
    }
}
