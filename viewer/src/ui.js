// The viewer's overlay: caption (frame, time, arc, motions, clearance) and controls (play/pause,
// timeline, speed, toggles). Plain DOM, styled here so the page needs nothing else.
const css = `
html, body { margin: 0; height: 100%; overflow: hidden; font: 13px/1.35 system-ui, sans-serif; background: #f2f4f7; }
canvas { display: block; }
#pv-caption { position: absolute; top: 8px; left: 10px; background: rgba(255,255,255,0.85); padding: 6px 9px;
  border-radius: 4px; color: #222; white-space: pre; pointer-events: none; }
#pv-caption .title { font-weight: 600; }
#pv-caption .warn { color: #c62828; }
#pv-controls { position: absolute; left: 0; right: 0; bottom: 0; display: flex; gap: 10px; align-items: center;
  padding: 7px 10px; background: rgba(255,255,255,0.9); border-top: 1px solid #ccd; flex-wrap: wrap; }
#pv-controls input[type=range] { flex: 1; min-width: 160px; }
#pv-controls button { min-width: 64px; }
#pv-controls label { user-select: none; }
`;

function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

function fmtClearance(c) {
  if (c === null || c === undefined || !Number.isFinite(c)) return 'n/a';
  return (c * 1000).toFixed(1) + ' mm' + (c < 0 ? ' (penetrating)' : '');
}

export function buildUi(data, handlers) {
  const style = el('style');
  style.textContent = css;
  document.head.appendChild(style);

  const caption = el('div', { id: 'pv-caption' });
  document.body.appendChild(caption);

  const controls = el('div', { id: 'pv-controls' });
  const play = el('button', { id: 'pv-play', type: 'button' }, 'Play');
  const slider = el('input', { id: 'pv-timeline', type: 'range', min: '0', max: String(Math.max(0, data.frames.length - 1)), step: '1', value: '0' });
  const speed = el('select', { id: 'pv-speed' });
  for (const s of [0.25, 0.5, 1, 2, 4]) {
    const o = el('option', { value: String(s) }, s + '×');
    if (s === 1) o.selected = true;
    speed.appendChild(o);
  }
  controls.append(play, slider, speed);

  const toggles = {};
  const available = {
    sensors: (data.sensors || []).length > 0,
    witness: data.frames.some((f) => (f.witness || []).length > 0),
    self: data.frames.some((f) => (f.self_witness || []).length > 0),
    clearance: data.frames.some((f) => Array.isArray(f.segment_clearance) || Array.isArray(f.segment_self_clearance)),
    cells: !!(data.cells && data.cells.points && data.cells.points.length),
  };
  const labels = { sensors: 'sensors', witness: 'closest pairs', self: 'self pairs', clearance: 'clearance colours',
    cells: 'C-space cells' };
  for (const name of Object.keys(labels)) {
    if (!available[name]) continue;
    const box = el('input', { type: 'checkbox', id: 'pv-toggle-' + name });
    if (name === 'cells') box.checked = true;
    box.addEventListener('change', () => handlers.onToggle(name, box.checked));
    const label = el('label');
    label.append(box, document.createTextNode(' ' + labels[name]));
    controls.appendChild(label);
    toggles[name] = box;
  }
  if (handlers.showControls) document.body.appendChild(controls);
  else Object.assign(caption.style, { top: 'auto', bottom: '8px' });  // pictures: keep the top clear

  let playing = false;
  const setPlaying = (p) => { playing = p; play.textContent = p ? 'Pause' : 'Play'; };
  play.addEventListener('click', () => { setPlaying(!playing); handlers.onPlay(playing); });
  slider.addEventListener('input', () => handlers.onFrame(Number(slider.value)));
  speed.addEventListener('change', () => handlers.onSpeed(Number(speed.value)));
  window.addEventListener('keydown', (e) => {
    if (e.key === ' ') { e.preventDefault(); play.click(); }
  });

  function update(i, f) {
    slider.value = String(i);
    caption.replaceChildren();
    caption.appendChild(el('div', { class: 'title' }, data.title || 'posture'));
    const lines = [
      `frame ${i + 1} / ${data.frames.length}   t = ${f.t.toFixed(2)} s`,
      `arc: ${f.arc || '-'}   motions: ${(f.motions || []).join(', ') || '-'}`,
      `clearance: ${fmtClearance(f.clearance)}${f.closest_pair ? '  (' + f.closest_pair.replace('|', ' – ') + ')' : ''}`,
    ];
    if (f.escape) lines.push(`escape: ${f.escape}`);
    if (f.balanced === false) lines.push('not balanced');
    caption.appendChild(document.createTextNode(lines.join('\n')));
    if (data.goal_reached === false) {
      caption.appendChild(el('div', { class: 'warn' }, 'goal not reached' + (data.note ? ': ' + data.note : '')));
    }
  }

  return {
    update,
    setPlaying,
    setToggle(name, on) {
      if (!toggles[name]) return false;
      toggles[name].checked = on;
      handlers.onToggle(name, on);
      return true;
    },
  };
}
