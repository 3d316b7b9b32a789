//! The solver thread: it owns the simulation and steps it at full speed; the UI talks to it
//! through commands and reads what it publishes (status, plot history, frames) without ever
//! waiting for a step.
//!
//! Frames: the UI raises `want_frame` once per displayed frame; between two steps the solver
//! checks that flag (one atomic load) and, when raised and something changed, copies the
//! positions and the shown field into a recycled buffer and puts it in the mailbox. So the
//! state is copied at most once per displayed frame, and never while the UI draws.

use super::display::full_path;
use super::fields::{DisplaySpec, Field, SceneKinds, Visible, fill_points};
use super::flows::{FlowSample, OpenBox, flow_sample, open_boxes, open_names, phreatic_surface};
use crate::case::{AnySimulation, Scene, build};
use crate::kerr::Prediction;
use crate::output::plate_log;
use crate::output::write_atomic;
use crate::output::{snapshot, write_vtu};
use crate::runner::SeriesWriter;
use crate::solver::physics::plate::PlateState;
use crate::solver::{Change, Material, Simulation, Vector};
use crate::with_sim;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What the UI asks of the solver.
#[derive(Debug)]
pub enum Command {
    /// Step continuously.
    Run,
    /// Stop stepping.
    Pause,
    /// One step, then pause.
    Step,
    /// Rebuild the simulation from this scene (reset, new case, changed geometry or solver).
    Reset(Box<Scene>),
    /// A live parameter change, applied before the next step.
    Change(Change),
    /// Write the current state as one `.vtu` file.
    SaveSnapshot(PathBuf),
    /// Write the plate's load-settlement history as plate.csv.
    ExportPlate(PathBuf),
    /// Start writing a `.vtu` + `.pvd` series at the case's interval into this folder, or stop.
    Record(Option<PathBuf>),
    /// Step on a pool of this many threads.
    Threads(usize),
    /// What the frames carry.
    Display(DisplaySpec),
    /// End the thread.
    Quit,
}

/// Positions and the shown field of the particles at one step.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// `[x, y, z, value]` per shown particle (in 2D z is 1 for water, 0 otherwise); shared with the renderer, and
    /// reused by the solver for the next frame once the UI has let go of it.
    pub points: Arc<Vec<[f32; 4]>>,
    /// The field of `value`.
    pub field: Option<Field>,
    /// The kinds of particle in `points`.
    pub visible: Visible,
    /// Simulated time.
    pub time: f64,
    /// Step number.
    pub step: u64,
    /// Changes with every rebuilt simulation.
    pub generation: u64,
    /// 2 or 3.
    pub dim: usize,
    /// Initial particle spacing.
    pub dx: f64,
    /// What the view fits: all particles across, and up to the top of the free particles and
    /// the plate (not the empty upper part of a container). None without particles.
    pub focus: Option<([f32; 3], [f32; 3])>,
    /// The reservoirs (with their levels now) and the drains.
    pub open: Vec<OpenBox>,
    /// The phreatic surface of a 2D seepage scene, as runs of points; None without seepage.
    pub phreatic: Option<Vec<Vec<[f32; 2]>>>,
}

/// The view's fit box of a simulation: the bounding box of every particle across, its top cut
/// to the highest free particle or plate particle (with one spacing of margin).
pub fn focus_box<V: Vector>(s: &Simulation<V>) -> Option<([f32; 3], [f32; 3])> {
    let p = &s.particles;
    let up = V::DIM - 1;
    let plate = s.plate.as_ref().map(|pl| pl.wall as u16);
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    let mut top = f32::MIN;
    for i in 0..p.len() {
        let x = p.pos[i].to_array3();
        for k in 0..3 {
            lo[k] = lo[k].min(x[k] as f32);
            hi[k] = hi[k].max(x[k] as f32);
        }
        if p.kind[i].is_free() || Some(p.group[i]) == plate {
            top = top.max(x[up] as f32);
        }
    }
    if lo[0] > hi[0] {
        return None;
    }
    if top > f32::MIN {
        hi[up] = hi[up].min(top + s.settings.dx as f32);
    }
    Some((lo, hi))
}

/// What the solver is doing.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// Building the simulation of a scene.
    Building,
    /// Waiting for Run or Step.
    Paused,
    /// Stepping.
    Running,
    /// Stopped by the divergence guard (message says where and why).
    Diverged(String),
    /// No simulation: the scene could not be built (message says why).
    Failed(String),
}

impl RunState {
    /// Short word for the status bar.
    pub fn label(&self) -> &'static str {
        match self {
            RunState::Building => "building",
            RunState::Paused => "paused",
            RunState::Running => "running",
            RunState::Diverged(_) => "diverged",
            RunState::Failed(_) => "failed",
        }
    }
}

/// The solver's state as the UI sees it (updated after every step and command).
#[derive(Clone, Debug)]
pub struct Status {
    /// Running, paused, ...
    pub state: RunState,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Last time step (s).
    pub dt: f64,
    /// Steps per wall-clock second over the last half second of running.
    pub steps_per_second: f64,
    /// All particles.
    pub particles: usize,
    /// Free particles.
    pub free_particles: usize,
    /// What the scene holds (fields offered).
    pub kinds: SceneKinds,
    /// The materials as the running simulation has them (live changes included).
    pub materials: Vec<Material>,
    /// Changes with every rebuilt simulation.
    pub generation: u64,
    /// Rayon threads stepping.
    pub threads: usize,
    /// Recording a series into this folder.
    pub recording: Option<PathBuf>,
    /// The scene has a plate.
    pub plate: bool,
    /// The unphysical-state monitor's warnings of the running simulation, in order.
    pub warnings: Vec<String>,
    /// Latest message for the user (saved files, refused changes, errors).
    pub message: Option<String>,
    /// Counts messages so the UI can tell a new one from an old one.
    pub message_id: u64,
    /// Each reservoir's level now (m).
    pub reservoir_levels: Vec<f64>,
    /// The levels a reservoir may be given: the domain's height (m).
    pub level_range: (f64, f64),
}

/// Time series for the plots, sampled by the solver.
#[derive(Clone, Debug, Default)]
pub struct History {
    /// (t, kinetic energy of the free particles).
    pub kinetic_energy: Vec<[f64; 2]>,
    /// The plate's state after every step (thinned to every second one when long).
    pub plate: Vec<PlateState>,
    /// Changes with every rebuilt simulation.
    pub generation: u64,
    /// Live changes applied to the running simulation, in order.
    pub markers: Vec<Marker>,
    /// The reservoirs' and drains' state, every tenth of the output interval.
    pub flows: Vec<FlowSample>,
    /// The reservoirs' names, then the drains'.
    pub open_names: (Vec<String>, Vec<String>),
    /// The water's reference density (kg/m³), for discharges as volumes.
    pub water_density: f64,
}

/// A live change, marked on the plots where it happened.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Simulated time of the change (s).
    pub time: f64,
    /// The plate's settlement then (m), if the scene has a plate.
    pub settlement: Option<f64>,
    /// What changed, e.g. "upper: material" or "plate speed 0.1 m/s".
    pub label: String,
}

/// Most samples kept per series; beyond it every second one is dropped.
const HISTORY_MAX: usize = 20_000;

fn push_sample<T>(v: &mut Vec<T>, s: T) {
    if v.len() >= HISTORY_MAX {
        let mut k = 0;
        v.retain(|_| {
            k += 1;
            k % 2 == 1
        });
    }
    v.push(s);
}

struct Shared {
    status: Mutex<Status>,
    history: Mutex<History>,
    mailbox: Mutex<Option<Frame>>,
    spare: Mutex<Option<Frame>>,
    want_frame: AtomicBool,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic on the other side must not take the UI down with it.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The UI's handle on the solver thread.
pub struct SolverHandle {
    tx: Sender<Command>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl SolverHandle {
    /// Starts the thread on a scene (paused). `wake` is called whenever there is something
    /// new to show (the UI passes its repaint request).
    pub fn start(scene: Scene, threads: Option<usize>, wake: impl Fn() + Send + 'static) -> Self {
        let shared = Arc::new(Shared {
            status: Mutex::new(Status {
                state: RunState::Building,
                time: 0.0,
                step: 0,
                dt: 0.0,
                steps_per_second: 0.0,
                particles: 0,
                free_particles: 0,
                kinds: SceneKinds::default(),
                materials: Vec::new(),
                generation: 0,
                threads: 0,
                recording: None,
                plate: false,
                warnings: Vec::new(),
                message: None,
                message_id: 0,
                reservoir_levels: Vec::new(),
                level_range: (0.0, 0.0),
            }),
            history: Mutex::new(History::default()),
            mailbox: Mutex::new(None),
            spare: Mutex::new(None),
            want_frame: AtomicBool::new(true),
        });
        let (tx, rx) = channel();
        let sh = shared.clone();
        let thread = std::thread::Builder::new()
            .name("tanah-solver".into())
            .spawn(move || {
                let mut worker = Worker::new(sh, rx, Box::new(wake));
                worker.reset(scene);
                worker.main(threads);
            })
            .expect("cannot start the solver thread");
        SolverHandle { tx, shared, thread: Some(thread) }
    }

    /// Sends a command (ignored if the thread has ended).
    pub fn send(&self, c: Command) {
        let _ = self.tx.send(c);
    }

    /// A sender for worker threads (file dialogs) that finish with a command.
    pub fn sender(&self) -> Sender<Command> {
        self.tx.clone()
    }

    /// A copy of the current status.
    pub fn status(&self) -> Status {
        lock(&self.shared.status).clone()
    }

    /// Runs `f` on the plot history without copying it.
    pub fn with_history<R>(&self, f: impl FnOnce(&History) -> R) -> R {
        f(&lock(&self.shared.history))
    }

    /// Asks for a frame for the next display refresh.
    pub fn request_frame(&self) {
        self.shared.want_frame.store(true, Ordering::Release);
    }

    /// The newest published frame, if one arrived since the last call.
    pub fn take_frame(&self) -> Option<Frame> {
        lock(&self.shared.mailbox).take()
    }

    /// True when a published frame waits to be taken.
    pub fn has_frame(&self) -> bool {
        lock(&self.shared.mailbox).is_some()
    }

    /// Hands a frame's buffers back for reuse.
    pub fn recycle(&self, frame: Frame) {
        *lock(&self.shared.spare) = Some(frame);
    }
}

impl Drop for SolverHandle {
    fn drop(&mut self) {
        let _ = self.tx.send(Command::Quit);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

enum Exit {
    Quit,
    Threads(usize),
}

struct Worker {
    shared: Arc<Shared>,
    rx: Receiver<Command>,
    wake: Box<dyn Fn() + Send>,
    sim: Option<AnySimulation>,
    scene: Option<Scene>,
    running: bool,
    display: DisplaySpec,
    generation: u64,
    published: Option<(u64, u64, DisplaySpec)>,
    series: Option<(PathBuf, SeriesWriter)>,
    rate: (Instant, u64),
    steps_per_second: f64,
    last_sample: Instant,
    message: Option<String>,
    message_id: u64,
    plate_done: bool,
    /// Simulated time of the next open-boundary sample.
    next_flow: f64,
}

impl Worker {
    fn new(shared: Arc<Shared>, rx: Receiver<Command>, wake: Box<dyn Fn() + Send>) -> Self {
        Worker {
            shared,
            rx,
            wake,
            sim: None,
            scene: None,
            running: false,
            display: DisplaySpec {
                field: Field::Pressure,
                visible: Visible { walls: false, ..Visible::ALL },
                colour_walls: false,
                exaggeration: 1.0,
                smooth: false,
            },
            generation: 0,
            published: None,
            series: None,
            rate: (Instant::now(), 0),
            steps_per_second: 0.0,
            last_sample: Instant::now(),
            message: None,
            message_id: 0,
            plate_done: false,
            next_flow: 0.0,
        }
    }

    /// Steps on pools of the requested size until told to quit.
    fn main(&mut self, mut threads: Option<usize>) {
        loop {
            let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build() {
                Ok(p) => p,
                Err(e) => {
                    self.say(format!("cannot start {threads:?} threads: {e}"));
                    return;
                }
            };
            match pool.install(|| self.run_loop()) {
                Exit::Quit => return,
                Exit::Threads(n) => threads = Some(n),
            }
        }
    }

    fn say(&mut self, m: String) {
        self.message = Some(m);
        self.message_id += 1;
        self.update_status();
        (self.wake)();
    }

    fn run_loop(&mut self) -> Exit {
        self.update_status();
        loop {
            // Commands first: a change applies before the next step.
            loop {
                let cmd = if self.running {
                    match self.rx.try_recv() {
                        Ok(c) => c,
                        Err(std::sync::mpsc::TryRecvError::Empty) => break,
                        Err(std::sync::mpsc::TryRecvError::Disconnected) => return Exit::Quit,
                    }
                } else {
                    match self.rx.recv_timeout(Duration::from_millis(15)) {
                        Ok(c) => c,
                        Err(RecvTimeoutError::Timeout) => break,
                        Err(RecvTimeoutError::Disconnected) => return Exit::Quit,
                    }
                };
                match cmd {
                    Command::Quit => return Exit::Quit,
                    Command::Threads(n) if n != rayon::current_num_threads() => return Exit::Threads(n),
                    c => self.handle(c),
                }
            }
            if self.running {
                self.step_once();
            }
            self.maybe_publish();
        }
    }

    fn handle(&mut self, c: Command) {
        match c {
            Command::Run => match &self.sim {
                Some(_) if self.diverged() => self.say("the run diverged: Reset to start again".into()),
                Some(_) => {
                    self.running = true;
                    self.rate = (Instant::now(), self.step());
                }
                None => self.say("no simulation to run: load a case that builds".into()),
            },
            Command::Pause => {
                self.running = false;
                self.steps_per_second = 0.0;
            }
            Command::Step => {
                self.running = false;
                if self.sim.is_some() && !self.diverged() {
                    self.step_once();
                    self.sample(true);
                }
            }
            Command::Reset(scene) => {
                self.running = false;
                self.reset(*scene);
            }
            Command::Change(change) => {
                let label = match &change {
                    Change::Material { index, .. } => {
                        let name = self
                            .sim
                            .as_ref()
                            .and_then(|sim| with_sim!(sim, s => s.materials.get(*index).map(|m| m.name.clone())));
                        format!("{}: material values", name.unwrap_or_else(|| format!("material {index}")))
                    }
                    Change::DampingSoil(d) => format!("soil damping {} until {} s", d.coefficient, d.until),
                    Change::DampingWater(d) => format!("water damping {} until {} s", d.coefficient, d.until),
                    Change::Cfl(c) => format!("cfl {c}"),
                    Change::PlateSpeed(v) => format!("plate speed {v} m/s"),
                    Change::ReservoirLevel { level, .. } => format!("river level {level} m"),
                };
                let r = match &mut self.sim {
                    Some(sim) => {
                        with_sim!(sim, s => s.apply(change).map(|_| (s.time, s.plate_state().map(|p| p.settlement))))
                    }
                    None => Err("no simulation".into()),
                };
                match r {
                    Ok((time, settlement)) => {
                        lock(&self.shared.history).markers.push(Marker { time, settlement, label: label.clone() });
                        self.say(format!("applied at t = {time:.3} s: {label}"));
                    }
                    Err(e) => self.say(format!("change refused: {e}")),
                }
            }
            Command::SaveSnapshot(path) => {
                let r = match &self.sim {
                    Some(sim) => with_sim!(sim, s => save_snapshot(s, &path)),
                    None => Err("no simulation to save".into()),
                };
                match r {
                    Ok(n) => self.say(format!("saved {n} particles to {}", full_path(&path))),
                    Err(e) => self.say(format!("snapshot not saved: {e}")),
                }
            }
            Command::ExportPlate(path) => {
                let rows = lock(&self.shared.history).plate.clone();
                let kerr = self.scene.as_ref().and_then(Prediction::from_scene);
                match write_plate_csv(&path, &rows, kerr.as_ref()) {
                    Ok(()) => self.say(format!("wrote {} plate rows to {}", rows.len(), full_path(&path))),
                    Err(e) => self.say(format!("plate.csv not written: {e}")),
                }
            }
            Command::Record(Some(dir)) => self.start_series(dir),
            Command::Record(None) => {
                if let Some((dir, s)) = self.series.take() {
                    self.say(format!("recorded {} snapshots into {}", s.count(), full_path(&dir)));
                }
            }
            Command::Threads(_) => {}
            Command::Display(d) => self.display = d,
            Command::Quit => {}
        }
        self.update_status();
        // the UI shows the new state (e.g. starts its display-rate polling after Run)
        (self.wake)();
    }

    fn diverged(&self) -> bool {
        matches!(lock(&self.shared.status).state, RunState::Diverged(_))
    }

    fn step(&self) -> u64 {
        self.sim.as_ref().map_or(0, |s| with_sim!(s, s => s.step))
    }

    fn start_series(&mut self, dir: PathBuf) {
        let Some(scene) = &self.scene else { return };
        match SeriesWriter::new(&dir, &scene.name, scene.output.interval) {
            Ok(mut w) => {
                let first = match &self.sim {
                    Some(sim) => with_sim!(sim, s => w.observe(s, true)),
                    None => Ok(()),
                };
                match first {
                    Ok(()) => {
                        self.say(format!("recording {}.pvd into {}", scene.name, full_path(&dir)));
                        self.series = Some((dir, w));
                    }
                    Err(e) => self.say(format!("cannot record: {e:#}")),
                }
            }
            Err(e) => self.say(format!("cannot record: {e:#}")),
        }
    }

    fn reset(&mut self, scene: Scene) {
        lock(&self.shared.status).state = RunState::Building;
        self.series = None;
        self.generation += 1;
        let built = build(&scene);
        *lock(&self.shared.history) = History { generation: self.generation, ..Default::default() };
        match built {
            Ok(sim) => {
                if let Some(state) = with_sim!(&sim, s => s.plate_state()) {
                    lock(&self.shared.history).plate.push(state);
                }
                let (reservoirs, drains, rho) = with_sim!(&sim, s => open_names(s));
                let mut h = lock(&self.shared.history);
                (h.open_names, h.water_density) = ((reservoirs, drains), rho);
                drop(h);
                self.sim = Some(sim);
                lock(&self.shared.status).state = RunState::Paused;
                self.sample(true);
            }
            Err(e) => {
                self.sim = None;
                lock(&self.shared.status).state = RunState::Failed(scene.refusal(&e));
            }
        }
        self.scene = Some(scene);
        self.plate_done = false;
        self.next_flow = 0.0;
        self.sample_flows();
        self.published = None;
        self.steps_per_second = 0.0;
        self.update_status();
        (self.wake)();
    }

    fn step_once(&mut self) {
        let Some(sim) = &mut self.sim else { return };
        let r = with_sim!(sim, s => s.step());
        if let Err(d) = r {
            self.running = false;
            lock(&self.shared.status).state = RunState::Diverged(d.to_string());
            self.say(format!("stopped: {d}"));
            self.update_status_with(false);
            return;
        }
        let written = match &mut self.series {
            Some((_, series)) => with_sim!(&*sim, s => series.observe(s, false)),
            None => Ok(()),
        };
        let (t, dt, plate, finished) = with_sim!(&*sim, s => (s.time, s.dt, s.plate_state(), s.finished()));
        if let Err(e) = written {
            self.series = None;
            self.say(format!("recording stopped: {e:#}"));
        }
        if let Some(state) = plate {
            push_sample(&mut lock(&self.shared.history).plate, state);
        }
        if t >= self.next_flow {
            self.sample_flows();
        }
        let end = self.scene.as_ref().map_or(f64::INFINITY, |s| s.solver.end_time);
        if self.running && t >= end && t - dt < end {
            self.running = false;
            self.say(format!("reached the case's end time {end} s: Run continues past it"));
        }
        if self.running && finished && !self.plate_done {
            self.plate_done = true;
            self.running = false;
            self.say("the plate reached its maximum settlement: Run goes on with it at rest".into());
        }
        let now = Instant::now();
        let el = now.duration_since(self.rate.0).as_secs_f64();
        if self.running && el >= 0.5 {
            let step = self.step();
            self.steps_per_second = (step - self.rate.1) as f64 / el;
            self.rate = (now, step);
        }
        self.sample(false);
        self.update_status_with(false);
    }

    /// Appends plot samples, at most 50 per wall-clock second while running.
    fn sample(&mut self, force: bool) {
        if !force && self.last_sample.elapsed() < Duration::from_millis(20) {
            return;
        }
        self.last_sample = Instant::now();
        let Some(sim) = &self.sim else { return };
        let (t, ke) = with_sim!(sim, s => (s.time, s.kinetic_energy()));
        let mut h = lock(&self.shared.history);
        if h.kinetic_energy.last().is_none_or(|l| l[0] < t) {
            push_sample(&mut h.kinetic_energy, [t, ke]);
        }
    }

    /// Appends an open-boundary sample (scenes with reservoirs or drains), the next due a tenth
    /// of the output interval later (reservoir.csv's rows).
    fn sample_flows(&mut self) {
        let Some(sim) = &self.sim else { return };
        let Some(sample) = with_sim!(sim, s => flow_sample(s)) else { return };
        let every = self.scene.as_ref().map_or(0.01, |s| 0.1 * s.output.interval);
        self.next_flow = sample.time + every;
        push_sample(&mut lock(&self.shared.history).flows, sample);
    }

    /// Refreshes the shared status; `full` after commands, light after steps.
    fn update_status(&mut self) {
        self.update_status_with(true);
    }

    fn update_status_with(&mut self, full: bool) {
        let mut st = lock(&self.shared.status);
        if let Some(sim) = &self.sim {
            with_sim!(sim, s => fill_status(&mut st, s, full));
            if st.state == RunState::Running || st.state == RunState::Paused {
                st.state = if self.running { RunState::Running } else { RunState::Paused };
            }
        } else {
            st.particles = 0;
            st.free_particles = 0;
            st.plate = false;
            st.materials.clear();
            st.reservoir_levels.clear();
        }
        st.steps_per_second = if self.running { self.steps_per_second } else { 0.0 };
        st.generation = self.generation;
        st.threads = rayon::current_num_threads();
        st.recording = self.series.as_ref().map(|(d, _)| d.clone());
        st.message = self.message.clone();
        st.message_id = self.message_id;
    }

    fn maybe_publish(&mut self) {
        if !self.shared.want_frame.load(Ordering::Acquire) {
            return;
        }
        let Some(sim) = &self.sim else { return };
        let step = with_sim!(sim, s => s.step);
        let key = (self.generation, step, self.display);
        if self.published == Some(key) {
            return;
        }
        let mut frame = lock(&self.shared.spare).take().unwrap_or_default();
        if Arc::get_mut(&mut frame.points).is_none() {
            frame.points = Arc::new(Vec::new());
        }
        let points = Arc::get_mut(&mut frame.points).expect("unique after the check");
        with_sim!(sim, s => {
            let d = &self.display;
            fill_points(s, d, points);
            frame.time = s.time;
            frame.step = s.step;
            frame.dim = dim_of(s);
            frame.dx = s.settings.dx;
            if frame.step == 0 || frame.focus.is_none() {
                frame.focus = focus_box(s);
            }
            frame.open = open_boxes(s);
            frame.phreatic = phreatic_surface(s);
        });
        frame.field = Some(self.display.field);
        frame.visible = self.display.visible;
        frame.generation = self.generation;
        self.shared.want_frame.store(false, Ordering::Release);
        if let Some(old) = lock(&self.shared.mailbox).replace(frame) {
            *lock(&self.shared.spare) = Some(old);
        }
        self.published = Some(key);
        // The UI asks for frames at most at display rate, so this wakes it at most that often.
        (self.wake)();
    }
}

fn dim_of<V: Vector>(_: &Simulation<V>) -> usize {
    V::DIM
}

/// Time, step, dt and levels always; the O(n) counts when `full` or the count changed, the
/// materials only when `full`.
fn fill_status<V: Vector>(st: &mut Status, s: &Simulation<V>, full: bool) {
    st.time = s.time;
    st.step = s.step;
    st.dt = s.dt;
    st.reservoir_levels.clear();
    if let Some(o) = s.open_boundaries_state() {
        st.reservoir_levels.extend((0..o.reservoirs.len()).map(|k| o.level(k, s.time)));
    }
    // a rebuilt simulation starts with none; a running one only ever adds to them
    if s.warnings().len() != st.warnings.len() {
        st.warnings = s.warnings().iter().map(|w| w.to_string()).collect();
    }
    // reservoirs and drains change the count from step to step
    if full || st.particles != s.particles.len() {
        st.particles = s.particles.len();
        st.free_particles = s.free_particles();
    }
    if full {
        st.plate = s.plate.is_some();
        st.kinds = SceneKinds::of(s);
        st.materials = s.materials.clone();
        let up = V::DIM - 1;
        st.level_range = (s.settings.domain_min[up], s.settings.domain_max[up]);
    }
}

fn save_snapshot<V: Vector>(s: &Simulation<V>, path: &std::path::Path) -> Result<usize, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let snap = snapshot(s);
    write_vtu(path, &snap).map_err(|e| e.to_string())?;
    Ok(snap.positions.len())
}

/// plate.csv of the history samples, in the format of the headless runs' log (with the Kerr
/// column when the scene has `[kerr]`).
fn write_plate_csv(path: &std::path::Path, rows: &[PlateState], kerr: Option<&Prediction>) -> Result<(), String> {
    if rows.is_empty() {
        return Err("this scene has no plate".into());
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let mut text = format!("{}\n", plate_log::header(kerr));
    for s in rows {
        text += &plate_log::row(s, kerr);
        text.push('\n');
    }
    write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}
