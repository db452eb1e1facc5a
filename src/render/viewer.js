(function () {
'use strict';
function fail(msg) {
  document.title = 'headstart view: error';
  document.body.setAttribute('data-error', String(msg));
  var e = document.getElementById('error');
  if (e) { e.textContent = 'The viewer failed: ' + msg; e.style.display = 'block'; }
}
window.addEventListener('error', function (ev) { fail(ev.message); });
var D = JSON.parse(document.getElementById('headstart-data').textContent);
var NS = 'http://www.w3.org/2000/svg';
var W = D.instance.width, H = D.instance.height;
var A = D.agents.length, T = D.tasks.length;
function el(tag, attrs, parent, text) {
  var e = document.createElementNS(NS, tag);
  for (var k in attrs) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}
var BASE = ['#1f77b4','#ff7f0e','#2ca02c','#d62728','#9467bd','#8c564b','#e377c2','#7f7f7f',
            '#bcbd22','#17becf'];
// Ten qualitative colours, then golden-angle hues at three lightnesses: distinct past ten.
function color(i) {
  if (i < 0) return '#222';
  if (i < BASE.length) return BASE[i];
  var h = (i * 137.508 + 325) % 360, l = [35, 60, 80][i % 3];
  return 'hsl(' + h.toFixed(1) + ',90%,' + l + '%)';
}
function fmt(x, d) { return x === null || x === undefined ? '-' : Number(x).toFixed(d === undefined ? 1 : d); }
// An agent's colour as text on white: darkened (hue kept) until its contrast is 4.5:1 (WCAG),
// the rule of render's textColor: pale yellows and beiges are unreadable as they are.
function rgbOf(i) {
  var c = color(i), m;
  if ((m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(c)))
    return [parseInt(m[1], 16) / 255, parseInt(m[2], 16) / 255, parseInt(m[3], 16) / 255];
  m = /hsl\(([\d.]+),(\d+)%,(\d+)%\)/.exec(c);
  var h = parseFloat(m[1]) / 360, sat = m[2] / 100, l = m[3] / 100;
  var q = l < 0.5 ? l * (1 + sat) : l + sat - l * sat, p = 2 * l - q;
  function ch(t) {
    t -= Math.floor(t);
    return t < 1 / 6 ? p + (q - p) * 6 * t : t < 0.5 ? q : t < 2 / 3 ? p + (q - p) * (2 / 3 - t) * 6 : p;
  }
  return [ch(h + 1 / 3), ch(h), ch(h - 1 / 3)];
}
function luminance(c) {
  var v = c.map(function (x) { return x <= 0.03928 ? x / 12.92 : Math.pow((x + 0.055) / 1.055, 2.4); });
  return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}
function textColor(i) {
  var c = rgbOf(i);
  for (var k = 1; k > 0; k -= 0.05) {
    var d = c.map(function (x) { return x * k; });
    if (1.05 / (luminance(d) + 0.05) >= 4.5)
      return 'rgb(' + d.map(function (x) { return Math.round(x * 255); }).join(',') + ')';
  }
  return '#000';
}
// Times as the instance's import wrote them: a unit (s, min, h), or clock times from an origin.
var TS = D.time || { unit: 's', unit_seconds: 1, clock: false, origin: 0 };
function two(n) { return (n < 10 ? '0' : '') + n; }
function moment(t) {
  if (t === null || t === undefined) return '-';
  if (!TS.clock) return String(+(t / TS.unit_seconds).toFixed(2));
  var w = Math.round(TS.origin + t), hms = two(Math.floor(w / 3600)) + ':' + two(Math.floor(w / 60) % 60);
  return w % 60 ? hms + ':' + two(w % 60) : hms;
}
function length(t) { return t === null || t === undefined ? '-' : (t / TS.unit_seconds).toFixed(1) + ' ' + TS.unit; }
function when(t) { return TS.clock ? moment(t) : length(t); }
function sy(y) { return H - y; }  // site metres, y up -> SVG y down

// ---- state (also in the address: #schedule=N&t=SECONDS) ----
var state = { s: 0, t: 0 };
(function () {
  var h = window.location.hash.replace(/^#/, '').split('&');
  for (var i = 0; i < h.length; ++i) {
    var kv = h[i].split('=');
    if (kv[0] === 'schedule' && kv.length > 1) {
      var n = parseInt(kv[1], 10);
      if (n >= 0 && n < D.schedules.length) state.s = n;
      else for (var j = 0; j < D.schedules.length; ++j)
        if (D.schedules[j].label === decodeURIComponent(kv[1])) state.s = j;
    }
    if (kv[0] === 't' && kv.length > 1 && isFinite(parseFloat(kv[1]))) state.t = parseFloat(kv[1]);
  }
})();
// The time axis ends just after the latest schedule's last finish (windows running on past it
// are cut, with an arrow); the latest deadline only where no schedule finishes anything.
var horizon = 0;
D.schedules.forEach(function (s) {
  s.tasks.forEach(function (t) { if (t.finish !== null) horizon = Math.max(horizon, t.finish); });
});
if (horizon > 0) horizon *= 1.04;
else D.tasks.forEach(function (t) { horizon = Math.max(horizon, t.deadline); });
if (!(horizon > 0)) horizon = 1;
state.t = Math.min(Math.max(0, state.t), horizon);

// ---- header ----
document.getElementById('title').textContent = D.title;
document.getElementById('summary').textContent = A + ' agents, ' + T + ' tasks, ' +
  D.obstacles.length + ' obstacles, ' + D.order.length + ' order constraints; ' +
  (D.instance.to_scale === false ? 'a layout from your travel times (not to scale)'
                                 : 'site ' + fmt(W, 0) + ' m x ' + fmt(H, 0) + ' m') + '; ' +
  (TS.clock ? 'clock times; ' : '') + D.schedules.length + ' schedule' +
  (D.schedules.length === 1 ? '' : 's') + '.';

// ---- the comparison table and the switch ----
var table = document.getElementById('schedules');
var pick = document.getElementById('pick');
D.schedules.forEach(function (s, n) {
  var tr = document.createElement('tr');
  tr.className = 'pick';
  tr.setAttribute('data-schedule', n);
  var late = [];
  s.tasks.forEach(function (t, k) { if (t.violations.length) late.push(D.tasks[k].id); });
  [s.label, s.feasible ? 'yes' : 'no', s.feasible_tasks + ' / ' + T, length(s.makespan),
   fmt(s.score, 2), late.length ? late.slice(0, 8).join(' ') + (late.length > 8 ? ' ...' : '') : '-']
    .forEach(function (v) { var td = document.createElement('td'); td.textContent = v; tr.appendChild(td); });
  tr.addEventListener('click', function () { select(n); });
  table.appendChild(tr);
  var o = document.createElement('option');
  o.value = n;
  o.textContent = s.label + (s.feasible ? '' : ' (infeasible)');
  pick.appendChild(o);
});
pick.addEventListener('change', function () { select(parseInt(pick.value, 10)); });

// ---- the site map ----
var map = document.getElementById('map');
var pad = Math.max(W, H) * 0.03;
map.setAttribute('viewBox', (-pad) + ' ' + (-pad) + ' ' + (W + 2 * pad) + ' ' + (H + 2 * pad));
var fs = Math.max(W, H) / 60;  // label size, scales with the site
el('rect', { x: 0, y: 0, width: W, height: H, fill: '#f7f7f2', stroke: '#555',
             'stroke-width': fs / 8 }, map);
D.obstacles.forEach(function (o) {
  var g = el('g', { 'class': 'obstacle' }, map);
  el('polygon', { points: o.polygon.map(function (p) { return p[0] + ',' + sy(p[1]); }).join(' '),
                  fill: o.kind === 'building' ? '#737884' : o.kind === 'stockpile' ? '#cca96b' : '#999',
                  stroke: '#333', 'stroke-width': fs / 12 }, g);
  el('title', {}, g, o.id + ' (' + o.kind + ')');
});
var routeLayer = el('g', { 'class': 'routes' }, map);
var orderLayer = el('g', { 'class': 'order' }, map);
el('defs', {}, map).innerHTML =
  '<marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" ' +
  'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#d9541a"/></marker>';
D.order.forEach(function (c) {
  var a = D.tasks[c.before].location, b = D.tasks[c.after].location;
  var dx = b[0] - a[0], dy = b[1] - a[1], len = Math.sqrt(dx * dx + dy * dy);
  if (!(len > 0)) return;
  var s = Math.min(0.45, 1.5 * fs / len);
  el('line', { x1: a[0] + dx * s, y1: sy(a[1] + dy * s), x2: b[0] - dx * s, y2: sy(b[1] - dy * s),
               stroke: '#d9541a', 'stroke-width': fs / 9, 'marker-end': 'url(#arrow)' }, orderLayer);
});
var taskLayer = el('g', { 'class': 'tasks' }, map);
// Tasks at one place (within a label's height) share a marker's spot: their labels stack
// downwards instead of printing over each other.
var stacked = {};
var taskMarks = D.tasks.map(function (t, k) {
  var g = el('g', { 'class': 'task', 'data-task': k }, taskLayer);
  var r = el('rect', { x: t.location[0] - fs / 2.6, y: sy(t.location[1]) - fs / 2.6,
                       width: fs / 1.3, height: fs / 1.3, stroke: '#111', 'stroke-width': fs / 14 }, g);
  var key = Math.round(t.location[0] / fs) + ',' + Math.round(t.location[1] / fs);
  var n = stacked[key] = (stacked[key] || 0) + 1;
  el('text', { x: t.location[0] + fs / 2, y: sy(t.location[1]) - fs / 3 + (n - 1) * fs * 0.85,
               'font-size': fs * 0.8, 'class': 'task-label' }, g, t.id);
  return r;
});
D.agents.forEach(function (a, i) {  // where each agent starts
  el('circle', { cx: a.start[0], cy: sy(a.start[1]), r: Math.max(a.radius, fs / 2.2), fill: 'none',
                 stroke: color(i), 'stroke-width': fs / 10, 'stroke-dasharray': fs / 5, 'class': 'start' }, map);
});
var agentLayer = el('g', { 'class': 'agents' }, map);
var agentMarks = D.agents.map(function (a, i) {
  var g = el('g', { 'class': 'agent', 'data-agent': i }, agentLayer);
  el('circle', { r: Math.max(a.radius, fs / 2.2), fill: color(i), stroke: '#000',
                 'stroke-width': fs / 12 }, g);
  el('text', { 'font-size': fs * 0.8, dx: fs * 0.7, dy: fs * 0.3, 'font-weight': 'bold',
               fill: textColor(i) }, g, a.id);
  return g;
});
// Scale bar: a round length near a fifth of the site's width (none for a layout made from a
// user's travel times: it has no metres).
(function () {
  if (D.instance.to_scale === false) {
    el('text', { x: 0, y: H + pad * 0.6 + fs / 3, 'font-size': fs * 0.8, 'class': 'scale' }, map,
       'layout from your travel times (not to scale)');
    return;
  }
  var target = W / 5, m = Math.pow(10, Math.floor(Math.log10(target))), len = m;
  [1, 2, 5, 10].forEach(function (f) { if (f * m <= target) len = f * m; });
  var g = el('g', { 'class': 'scale' }, map);
  el('line', { x1: 0, y1: H + pad * 0.6, x2: len, y2: H + pad * 0.6, stroke: '#000',
               'stroke-width': fs / 6 }, g);
  el('text', { x: len + fs / 2, y: H + pad * 0.6 + fs / 3, 'font-size': fs * 0.8 }, g, len + ' m');
})();

// ---- the Gantt chart ----
var gantt = document.getElementById('gantt');
// The chart's drawing units are the page's pixels (its width as laid out), so its 12 px text is
// 12 px on screen however wide the window.
var GW = Math.max(640, Math.round(gantt.getBoundingClientRect().width) || 1000);
var label = 12, rowH = 30, top = 30, GH;
D.agents.forEach(function (a) { label = Math.max(label, 8 + 7.5 * a.id.length); });
label = Math.min(label, 160);
GH = top + A * rowH + 46;
var gx = function (t) { return label + (t / horizon) * (GW - label - 12); };
gantt.setAttribute('viewBox', '0 0 ' + GW + ' ' + GH);
var ganttTitle = el('text', { x: 4, y: 16, 'font-size': 14, 'font-weight': 'bold' }, gantt, '');
for (var i = 0; i < A; ++i) {
  el('rect', { x: label, y: top + i * rowH, width: GW - label - 12, height: rowH,
               fill: i % 2 ? '#f5f5f5' : '#ebebeb' }, gantt);
  el('text', { x: 4, y: top + i * rowH + rowH * 0.65, 'font-size': 12, fill: textColor(i),
               'class': 'agent-label' }, gantt, D.agents[i].id);
}
(function () {  // ticks at round steps (render's TimeScale::tickStep), clock times from a round one
  var raw = horizon / 8, step, first = 0;
  if (TS.clock) {
    var minutes = [1, 2, 5, 10, 15, 30, 60, 120, 180, 360, 720, 1440], n = 0;
    while (n + 1 < minutes.length && minutes[n] * 60 < raw * 0.77) ++n;
    step = minutes[n] * 60;
    first = Math.ceil(TS.origin / step - 1e-9) * step - TS.origin;
  } else {
    var u = raw / TS.unit_seconds, m = Math.pow(10, Math.floor(Math.log10(u)));
    step = m;
    [1, 2, 2.5, 5, 10].forEach(function (f) { if (f * m <= u * 1.3) step = f * m; });
    step *= TS.unit_seconds;
  }
  var y = top + A * rowH;
  el('line', { x1: label, y1: y, x2: GW - 12, y2: y, stroke: '#333' }, gantt);
  for (var t = first; t <= horizon + 1e-9; t += step) {
    el('line', { x1: gx(t), y1: top, x2: gx(t), y2: y + 4, stroke: '#ccc', 'stroke-width': 0.6 }, gantt);
    el('text', { x: gx(t), y: y + 16, 'font-size': 12, 'text-anchor': 'middle' }, gantt, moment(t));
  }
  el('text', { x: (label + GW) / 2, y: y + 36, 'font-size': 13, 'text-anchor': 'middle' }, gantt,
     TS.clock ? 'clock time' : 'time (' + TS.unit + ')');
})();
var ganttLayer = el('g', { 'class': 'bars' }, gantt);
var cursor = el('line', { y1: top - 4, y2: top + A * rowH, stroke: '#000', 'stroke-width': 1.5 }, gantt);

// ---- hover details ----
var tip = document.getElementById('tip');
function taskDetails(k) {
  var t = D.tasks[k], s = D.schedules[state.s].tasks[k];
  var lines = [t.id + ': window [' + moment(t.release) + ', ' + moment(t.deadline) + ']' + (TS.clock ? '' : ' ' + TS.unit)];
  if (s.agent >= 0) {
    lines.push('agent ' + D.agents[s.agent].id + ', start ' + when(s.start) + ', finish ' + when(s.finish));
  } else {
    lines.push('not assigned');
  }
  var able = [];
  t.durations.forEach(function (d, i) { if (d !== null) able.push(D.agents[i].id + ' ' + length(d)); });
  lines.push('durations: ' + able.join(', '));
  s.violations.forEach(function (v) { lines.push('violation: ' + v); });
  return lines.join('\n');
}
function hover(ev) {
  var n = ev.target.closest ? ev.target.closest('[data-task]') : null;
  if (!n) { tip.style.display = 'none'; return; }
  tip.textContent = taskDetails(parseInt(n.getAttribute('data-task'), 10));
  tip.style.left = (ev.clientX + 14) + 'px';
  tip.style.top = (ev.clientY + 14) + 'px';
  tip.style.display = 'block';
}
[map, gantt].forEach(function (e) {
  e.addEventListener('mousemove', hover);
  e.addEventListener('mouseleave', function () { tip.style.display = 'none'; });
});

// ---- drawing one schedule ----
function clear(g) { while (g.firstChild) g.removeChild(g.firstChild); }
function drawSchedule() {
  var S = D.schedules[state.s];
  clear(routeLayer);
  clear(ganttLayer);
  S.routes.forEach(function (legs, i) {
    var pts = [];
    legs.forEach(function (l) { l.path.forEach(function (p, j) { if (j > 0 || pts.length === 0) pts.push(p); }); });
    if (pts.length > 1)
      el('polyline', { points: pts.map(function (p) { return p[0] + ',' + sy(p[1]); }).join(' '),
                       fill: 'none', stroke: color(i), 'stroke-width': fs / 6, 'stroke-opacity': 0.8,
                       'class': 'route', 'data-agent': i }, routeLayer);
  });
  S.tasks.forEach(function (t, k) {
    taskMarks[k].setAttribute('fill', color(t.agent));
    taskMarks[k].setAttribute('stroke', t.violations.length ? '#e00' : '#111');
    taskMarks[k].setAttribute('stroke-width', t.violations.length ? fs / 5 : fs / 14);
  });
  ganttTitle.textContent = S.label + ': ' + (S.feasible ? 'feasible' : 'infeasible (' +
    (T - S.feasible_tasks) + ' of ' + T + ' tasks violate their constraints)') +
    ', makespan ' + length(S.makespan) + ', score ' + fmt(S.score, 2);
  // Windows, travel (solid thin), waiting (dashed), work (boxes), violations (triangles).
  // Each box's label inside it where it fits, else just right of it where the row is free until
  // the next box, else none (hover names it): data-label says which.
  S.routes.forEach(function (legs, i) {
    var y = top + i * rowH;
    legs.forEach(function (l, n) {
      var t = S.tasks[l.task], w = D.tasks[l.task];
      var end = Math.min(w.deadline, horizon);
      el('line', { x1: gx(Math.min(w.release, horizon)), x2: gx(end), y1: y + rowH - 3, y2: y + rowH - 3,
                   stroke: '#555', 'stroke-width': 1.4, 'class': 'window', 'data-task': l.task }, ganttLayer);
      if (w.deadline > horizon)
        el('path', { d: 'M' + gx(end) + ',' + (y + rowH - 3) + ' l-6,-3 l0,6 z', fill: '#555' }, ganttLayer);
      if (l.arrive > l.depart)
        el('line', { x1: gx(l.depart), x2: gx(l.arrive), y1: y + rowH / 2, y2: y + rowH / 2,
                     stroke: color(i), 'stroke-width': 2, 'class': 'travel' }, ganttLayer);
      if (t.start > l.arrive + 1e-9)
        el('line', { x1: gx(l.arrive), x2: gx(t.start), y1: y + rowH / 2, y2: y + rowH / 2,
                     stroke: '#666', 'stroke-width': 2, 'stroke-dasharray': '3,3', 'class': 'wait' }, ganttLayer);
      var g = el('g', { 'class': 'task-bar', 'data-task': l.task }, ganttLayer);
      el('rect', { x: gx(t.start), y: y + 4, width: Math.max(1, gx(t.finish) - gx(t.start)),
                   height: rowH - 10, fill: color(i), 'fill-opacity': 0.85,
                   stroke: t.violations.length ? '#e00' : '#333',
                   'stroke-width': t.violations.length ? 2.5 : 0.8 }, g);
      var wide = w.id.length * 6.6 + 4, next = n + 1 < legs.length ? gx(S.tasks[legs[n + 1].task].start) : GW - 12;
      if (gx(t.finish) - gx(t.start) > wide) {
        g.setAttribute('data-label', 'inside');
        el('text', { x: gx(t.start) + 2, y: y + rowH * 0.62, 'font-size': 11 }, g, w.id);
      } else if (gx(t.finish) + 2 + wide < next) {
        g.setAttribute('data-label', 'beside');
        el('text', { x: gx(t.finish) + 2, y: y + rowH * 0.62, 'font-size': 11 }, g, w.id);
      } else {
        g.setAttribute('data-label', 'hover');
      }
      if (t.violations.length) {
        var cx = gx(t.finish);
        el('path', { d: 'M' + cx + ',' + (y + 1) + ' l5,9 l-10,0 z', fill: '#e00', 'class': 'violation' }, g);
      }
    });
  });
  if (S.makespan !== null) {
    el('line', { x1: gx(S.makespan), x2: gx(S.makespan), y1: top - 6, y2: top + A * rowH,
                 stroke: '#c00', 'stroke-dasharray': '6,3', 'stroke-width': 1.5, 'class': 'makespan' }, ganttLayer);
    var ms = 'makespan ' + length(S.makespan) + (TS.clock ? ' (ends ' + moment(S.makespan) + ')' : '');
    el('text', { x: Math.min(gx(S.makespan) + 3, GW - 8 - 6.6 * ms.length), y: top - 8, 'font-size': 12,
                 fill: '#c00' }, ganttLayer, ms);
  }
  Array.prototype.forEach.call(table.children, function (tr) {
    tr.classList.toggle('current', parseInt(tr.getAttribute('data-schedule'), 10) === state.s);
  });
  pick.value = state.s;
  document.body.setAttribute('data-schedule', S.label);
}

// ---- agents at time t ----
function along(path, f) {
  var len = 0, seg = [];
  for (var j = 1; j < path.length; ++j) {
    var d = Math.hypot(path[j][0] - path[j - 1][0], path[j][1] - path[j - 1][1]);
    seg.push(d); len += d;
  }
  if (!(len > 0)) return path[path.length - 1];
  var want = f * len;
  for (var j2 = 1; j2 < path.length; ++j2) {
    if (want <= seg[j2 - 1] || j2 === path.length - 1) {
      var g = seg[j2 - 1] > 0 ? Math.min(1, want / seg[j2 - 1]) : 1;
      return [path[j2 - 1][0] + g * (path[j2][0] - path[j2 - 1][0]),
              path[j2 - 1][1] + g * (path[j2][1] - path[j2 - 1][1])];
    }
    want -= seg[j2 - 1];
  }
  return path[path.length - 1];
}
function where(i, t) {
  var S = D.schedules[state.s], legs = S.routes[i], at = D.agents[i].start;
  for (var n = 0; n < legs.length; ++n) {
    var l = legs[n], st = S.tasks[l.task], id = D.tasks[l.task].id;
    if (t < l.depart) return { p: at, what: 'idle' };
    if (t < l.arrive) return { p: along(l.path, (t - l.depart) / (l.arrive - l.depart)), what: 'travelling to ' + id };
    if (t < st.start) return { p: D.tasks[l.task].location, what: 'waiting at ' + id + ' until ' + when(st.start) };
    if (t < st.finish) return { p: D.tasks[l.task].location, what: 'working on ' + id + ' until ' + when(st.finish) };
    at = D.tasks[l.task].location;
  }
  return { p: at, what: legs.length ? 'done' : 'unused' };
}
var states = document.getElementById('states');
function moveAgents() {
  clear(states);
  for (var i = 0; i < A; ++i) {
    var w = where(i, state.t);
    agentMarks[i].setAttribute('transform', 'translate(' + w.p[0] + ',' + sy(w.p[1]) + ')');
    var li = document.createElement('li');
    li.textContent = D.agents[i].id + ': ' + w.what;
    li.style.color = textColor(i);
    li.setAttribute('data-agent', i);
    states.appendChild(li);
  }
  cursor.setAttribute('x1', gx(state.t));
  cursor.setAttribute('x2', gx(state.t));
  document.getElementById('now').textContent = TS.clock ? moment(state.t) : 't = ' + length(state.t);
  document.getElementById('slider').value = state.t;
}
function remember() {
  if (window.history && window.history.replaceState)
    try { window.history.replaceState(null, '', '#schedule=' + state.s + '&t=' + fmt(state.t)); } catch (e) { }
}
function select(n) { state.s = n; drawSchedule(); moveAgents(); remember(); }
var slider = document.getElementById('slider');
slider.max = horizon;
slider.step = horizon / 1000;
slider.addEventListener('input', function () { state.t = parseFloat(slider.value); moveAgents(); remember(); });
var playing = false, last = 0;
function frame(ts) {
  if (!playing) return;
  if (last) state.t = Math.min(horizon, state.t + (ts - last) / 1000 * horizon / 20);
  last = ts;
  moveAgents();
  if (state.t >= horizon) { playing = false; document.getElementById('play').textContent = 'play'; remember(); return; }
  window.requestAnimationFrame(frame);
}
document.getElementById('play').addEventListener('click', function () {
  playing = !playing;
  this.textContent = playing ? 'pause' : 'play';
  if (playing) { if (state.t >= horizon) state.t = 0; last = 0; window.requestAnimationFrame(frame); }
  else remember();
});
drawSchedule();
moveAgents();
document.title = 'headstart view: ' + D.instance.name;
// What the browser laid out, for the tests (tests/test_pages.cpp): the Gantt chart's width and
// the size its text has on screen.
(function () {
  var r = gantt.getBoundingClientRect();
  document.body.setAttribute('data-gantt-width', Math.round(r.width));
  document.body.setAttribute('data-window-width', window.innerWidth);
  document.body.setAttribute('data-gantt-text-px', (12 * r.width / GW).toFixed(1));
  Array.prototype.forEach.call(states.children, function (li) {
    var b = li.getBoundingClientRect();
    li.setAttribute('data-rect', [b.left, b.top, b.width, b.height].map(Math.round).join(','));
  });
})();
document.body.setAttribute('data-ready', 'yes');
document.body.setAttribute('data-schedules', D.schedules.length);
})();
