// Reading the embedded replay data and sampling it at arbitrary times.

export const FORMAT = 'hitrack-replay-1';

// Reads and checks the JSON the page carries in <script id="hitrack-replay">.
// Throws with a message meant for the page (and the console) on anything the
// viewer cannot show, rather than failing later in some drawing routine.
export function readReplay(doc = document) {
  const element = doc.getElementById('hitrack-replay');
  if (!element) throw new Error('the page has no replay data (a script element with id "hitrack-replay")');
  let data;
  try {
    data = JSON.parse(element.textContent);
  } catch (err) {
    throw new Error(`the replay data is not valid JSON: ${err.message}`);
  }
  validate(data);
  return data;
}

function validate(data) {
  if (!data || data.format !== FORMAT) {
    throw new Error(`unsupported replay format ${JSON.stringify(data && data.format)} (expected "${FORMAT}")`);
  }
  const n = data.t && data.t.length;
  if (!n) throw new Error('the replay has no samples');
  for (let k = 1; k < n; k++) {
    if (!(data.t[k] > data.t[k - 1])) throw new Error(`the sample times are not increasing at index ${k}`);
  }
  const sized = ['q', 'ee', 'tau'].concat(data.q_desired ? ['q_desired'] : [], data.ee_desired ? ['ee_desired'] : []);
  for (const key of sized) {
    if (!Array.isArray(data[key]) || data[key].length !== n) {
      throw new Error(`"${key}" must have one row per sample (${n})`);
    }
  }
  const dof = data.joint_names.length;
  if (data.q[0].length !== dof) throw new Error(`q has ${data.q[0].length} columns, joint_names ${dof}`);
  data.tasks = data.tasks || [];
  data.events = data.events || [];
}

// Index k of the last sample with t[k] <= time (time clamped to the log).
export function sampleIndex(t, time) {
  if (!(time > t[0])) return 0;
  const last = t.length - 1;
  if (time >= t[last]) return last;
  let lo = 0;
  let hi = last;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Linear interpolation of the rows of `rows` at `time`, written into `out`.
// At a sample time the row is copied as it is: the pose shown at t[k] must be
// exactly q[k] (the tests compare it with the C++ kinematics to 1e-6), which
// a blend with weight 0 would also give, but only up to -0 and NaN quirks.
export function sampleRows(t, rows, time, out) {
  const k = sampleIndex(t, time);
  const a = rows[k];
  if (k === t.length - 1 || time <= t[k]) {
    for (let i = 0; i < a.length; i++) out[i] = a[i];
    return out;
  }
  const b = rows[k + 1];
  const w = (time - t[k]) / (t[k + 1] - t[k]);
  for (let i = 0; i < a.length; i++) out[i] = a[i] + (b[i] - a[i]) * w;
  return out;
}
