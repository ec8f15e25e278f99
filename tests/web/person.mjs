// The scripted person: presses feedback keys in the live page (playwright's keyboard, through the
// page's own key handler) at human rates, judging from the scene as the page draws it — the
// labelled shapes of window.gairlPage.frame.scene, which are what scene.js paints — never from
// the environment's state. Seeded: the same seed makes the same choices for the same frames.
//
// Rates (issue #20): at most 2 presses per second (≥ 500 ms apart); each press comes 300–700 ms
// after the frame it judged was painted; ~10 % of presses are mistakes (the sign flipped); idle
// stretches of 5–20 s after every 20–60 s of attention; no press when the scene is unclear.
// The person looks at the page every 100 ms and keeps what it saw for the current episode.
//
// Judgement per task (speeds are per shown step: the person counts the steps on the page, so the
// frame rate does not change its verdicts):
// - CartPole-v1 — the pole's lean θ (from the drawn pole's axis, + = right) and its change over
//   the last ~4 steps, the cart's position and drift. Fail: the pole has fallen past 12° or the
//   cart left the track. Goal: the episode reaches step 499 (the page's step counter). Good: the
//   lean is small and steady (|θ| < 2°) or is being brought back (|θ| falling). Bad: the lean grows
//   past 2°, or the cart drifts out beyond 1.6 m.
// - MountainCar-v0 — the car's x along the drawn track, its height read off the track line and
//   its speed over the last ~4 steps, as the energy ½v² + g·h the person sees the car gain or
//   lose. Goal: the car reaches the flag. Good: the swing grows (energy up). Bad: it shrinks.
// - LunarLander-v2 — the hull's centre, tilt (its longest, bottom edge) and velocity, the pad between the
//   two flag poles, the legs. Goal: both legs down between the flags, nearly still. Fail: the hull
//   tilts past 70° or leaves the view. Good/bad: a score of upright (|tilt| < 0.2 rad), a gentle
//   descent (0.2–1.5 units/s down while above the pad), moving toward the pad centre; bad when
//   tilting past 0.4 rad, falling faster than 2.5 units/s, or drifting away from the pad.
// Any other task: no presses.
//   const p = new ScriptedPerson(page, { seed: 1, task: 'CartPole-v1' }); await p.run(untilFn);

const FPS_LUNAR = 50;  // LunarLander steps per simulated second (for its speeds in units/s)

// mulberry32: a small seeded generator (the person's choices and timings).
function seeded(seed) {
  let a = (seed >>> 0) || 0x9e3779b9;
  return () => {
    a = (a + 0x6d2b79f5) | 0;
    let t = Math.imul(a ^ (a >>> 15), 1 | a);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
const shape = (scene, label) => scene.shapes.find((s) => s.label === label);
const shapesOf = (scene, label) => scene.shapes.filter((s) => s.label === label);
const mean = (pts) => [pts.reduce((a, p) => a + p[0], 0) / pts.length, pts.reduce((a, p) => a + p[1], 0) / pts.length];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// What the person takes from a drawn frame, per task.
const perceive = {
  'CartPole-v1'(scene) {
    const cart = shape(scene, 'cart'), pole = shape(scene, 'pole');
    if (!cart || !pole) return null;
    const [bx, by] = mean(pole.points.slice(0, 2)), [tx, ty] = mean(pole.points.slice(2, 4));
    return { x: mean(cart.points)[0], lean: Math.atan2(tx - bx, ty - by) };
  },
  'MountainCar-v0'(scene) {
    const car = shape(scene, 'car'), track = shape(scene, 'track'), flag = shape(scene, 'flag');
    if (!car || !track || !flag) return null;
    const x = mean(car.points)[0];
    const pts = track.points;
    let i = pts.findIndex((p) => p[0] >= x);
    if (i <= 0) i = 1;
    const [x0, y0] = pts[i - 1], [x1, y1] = pts[i];
    return { x, h: y0 + (y1 - y0) * ((x - x0) / (x1 - x0 || 1)), flag: flag.points[0][0] };
  },
  'LunarLander-v2'(scene) {
    const hull = shape(scene, 'hull'), poles = shapesOf(scene, 'pole');
    if (!hull || poles.length < 2) return null;
    const [cx, cy] = mean(hull.points);
    // The hull's longest edge is its bottom (34 of Gymnasium's px); counter-clockwise, it runs
    // left to right when the lander is upright.
    const P = hull.points, len = (i) => Math.hypot(...[0, 1].map((k) => P[(i + 1) % P.length][k] - P[i][k]));
    const i = P.reduce((best, _, j) => (len(j) > len(best) ? j : best), 0);
    const [a, b] = [P[i], P[(i + 1) % P.length]];
    const legs = [shape(scene, 'leg_left'), shape(scene, 'leg_right')].filter(Boolean);
    const footY = legs.map((l) => Math.min(...l.points.map((p) => p[1])));
    const padX = poles.map((p) => p.points[0][0]);
    return { x: cx, y: cy, tilt: Math.atan2(b[1] - a[1], b[0] - a[0]), footY,
             padL: Math.min(...padX), padR: Math.max(...padX), padY: poles[0].points[0][1],
             view: scene.view };
  },
};

// The verdict on what was seen: 'good', 'bad', 'goal', 'fail' or null (nothing clear).
// `seen` holds this episode's sightings {step, v}; the last is the frame judged.
const judge = {
  'CartPole-v1'(seen, flags) {
    const now = seen[seen.length - 1], then = back(seen, 4);
    if (Math.abs(now.v.lean) > 12 * Math.PI / 180 || Math.abs(now.v.x) > 2.4) return once(flags, 'fail');
    if (now.step >= 499) return once(flags, 'goal');
    if (!then) return null;
    const deg = 180 / Math.PI, lean = now.v.lean * deg, dlean = (now.v.lean - then.v.lean) * deg;
    const drift = now.v.x - then.v.x;
    if (Math.abs(now.v.x) > 1.6 && now.v.x * drift > 0) return 'bad';
    if (Math.abs(lean) < 2 && Math.abs(dlean) < 1) return 'good';
    if (Math.abs(lean) >= 2 && lean * dlean > 0.05) return 'bad';
    if (lean * dlean < -0.05) return 'good';
    return null;
  },
  'MountainCar-v0'(seen, flags) {
    const now = seen[seen.length - 1], then = back(seen, 4);
    if (now.v.x >= now.v.flag) return once(flags, 'goal');
    const prev = then && back(seen, 8, then.step);
    if (!prev) return null;
    // Speed per step from two sightings; the drawn track's height h = 0.45·sin(3x) + 0.55 gives
    // the potential g·sin(3x)/3 with the task's g = 0.0025 per step².
    const energy = (a, b) => 0.5 * ((b.v.x - a.v.x) / (b.step - a.step)) ** 2 + (0.0025 / 3) * (b.v.h - 0.55) / 0.45;
    const d = energy(then, now) - energy(prev, then);
    if (Math.abs(d) < 2e-6) return null;
    return d > 0 ? 'good' : 'bad';
  },
  'LunarLander-v2'(seen, flags) {
    const now = seen[seen.length - 1], then = back(seen, 4), v = now.v;
    const [x0, x1, , y1] = v.view;
    if (Math.abs(v.tilt) > 70 * Math.PI / 180 || v.x < x0 || v.x > x1 || v.y > y1) return once(flags, 'fail');
    if (!then) return null;
    const dt = (now.step - then.step) / FPS_LUNAR;
    const vx = (v.x - then.v.x) / dt, vy = (v.y - then.v.y) / dt;
    const onPad = v.x > v.padL && v.x < v.padR;
    const down = v.footY.length === 2 && v.footY.every((f) => f <= v.padY + 0.15);
    if (down && onPad && Math.abs(vx) < 0.2 && Math.abs(vy) < 0.2) return once(flags, 'goal');
    if (down) return null;
    const centre = (v.padL + v.padR) / 2, off = v.x - centre;
    let score = 0;
    score += Math.abs(v.tilt) < 0.2 ? 1 : Math.abs(v.tilt) > 0.4 ? -1 : 0;
    score += vy < -2.5 ? -1 : vy < -0.2 && vy > -1.5 && v.y > v.padY ? 1 : 0;
    score += Math.abs(off) > 1 ? (off * vx < 0 ? 1 : off * vx > 0.3 ? -1 : 0) : (Math.abs(vx) < 0.5 ? 1 : 0);
    return score >= 2 ? 'good' : score <= -1 ? 'bad' : null;
  },
};
// The sighting about `steps` steps before the last (or before step `from`), if seen.
function back(seen, steps, from = seen[seen.length - 1].step) {
  for (let i = seen.length - 1; i >= 0; i--) if (seen[i].step <= from - steps) return seen[i];
  return null;
}
// Goal and fail are pressed once per episode.
function once(flags, kind) {
  if (flags.has(kind)) return null;
  flags.add(kind);
  return kind;
}
const keyOf = { good: 'ArrowUp', bad: 'ArrowDown', goal: 'g', fail: 'f' };
const flip = { good: 'bad', bad: 'good', goal: 'fail', fail: 'goal' };

export class ScriptedPerson {
  constructor(page, { seed = 0, task, mistakes = 0.1, idle = true } = {}) {
    this.page = page;
    this.task = task;
    this.rand = seeded(seed * 2654435761 + 1);
    this.mistakes = mistakes;
    this.idle = idle;
    this.log = [];  // {kind, judged: frame id, intended, mistaken, delay_ms}
  }
  uniform(lo, hi) { return lo + (hi - lo) * this.rand(); }
  // The frame on screen: its id, episode, step, when it was painted, and what it shows.
  look() {
    return this.page.evaluate(() => {
      const g = window.gairlPage, f = g.frame;
      return f && f.scene ? { id: f.id, episode: f.episode, step: f.step, shownAt: g.shownAt,
        now: performance.now() / 1000, phase: f.phase, scene: { view: f.scene.view, shapes: f.scene.shapes } } : null;
    });
  }
  // Looks and presses until `done()` resolves true.
  async run(done) {
    const see = perceive[this.task], rule = judge[this.task];
    if (!see) return;
    let episode = -1, seen = [], flags = new Set(), lastPress = -Infinity;
    let attentionEnds = Date.now() + this.uniform(20e3, 60e3);
    while (!(await done())) {
      if (this.idle && Date.now() > attentionEnds) {
        await sleep(this.uniform(5e3, 20e3));
        attentionEnds = Date.now() + this.uniform(20e3, 60e3);
        seen = [];
        continue;
      }
      const f = await this.look().catch(() => null);
      if (!f) { await sleep(100); continue; }
      if (f.episode !== episode) { episode = f.episode; seen = []; flags = new Set(); }
      const v = see(f.scene);
      if (v && (!seen.length || seen[seen.length - 1].step !== f.step)) seen.push({ step: f.step, v });
      if (seen.length > 200) seen.splice(0, 100);
      const verdict = v && Date.now() - lastPress >= 500 ? rule(seen, flags) : null;
      if (!verdict) { await sleep(100); continue; }
      // React 300–700 ms after the judged frame was painted; never two presses within 500 ms.
      const delay = this.uniform(300, 700) - Math.max(0, (f.now - f.shownAt) * 1000);
      const wait = Math.max(delay, lastPress + 500 - Date.now(), 0);
      await sleep(wait);
      const mistaken = this.rand() < this.mistakes;
      const kind = mistaken ? flip[verdict] : verdict;
      await this.page.keyboard.press(keyOf[kind]);
      lastPress = Date.now();
      this.log.push({ kind, intended: verdict, mistaken, judged: f.id, delay_ms: Math.round(wait + (f.now - f.shownAt) * 1000) });
      await sleep(this.uniform(0, 600));  // a moment before looking again
    }
  }
}
