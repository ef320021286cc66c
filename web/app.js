// scadas driver page: one WebSocket to the server; no framework, nothing fetched from elsewhere.
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const params = new URLSearchParams(location.search);
  const token = params.get('token');
  let ws = null;
  let pending = null;        // {name, arguments, turn}
  let muted = localStorage.getItem('scadas.muted') === '1';
  let frameUrl = null;
  let retry = 500;
  // Turn numbers are per conversation: a restarted server counts from 1 again
  // under a new "conversation" id, and the page must not take its turns for
  // ones it has shown already.
  let conversation = null;
  const seenTurns = new Set();
  const units = { speed: 'mph' };
  // What the server offers (state.speech): on-board recognition of
  // push-to-talk audio, and who speaks the replies ("onboard": it sends a
  // WAV of each sentence; "browser": this page's speechSynthesis).
  let serverSpeech = { listens: false, speaks: 'browser' };
  let myClient = null;
  let speechFor = null;  // the "speech" message whose WAV comes next

  // ------------------------------------------------------------ connection
  function connect() {
    const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
    const url = proto + '//' + location.host + '/ws' + (token ? '?token=' + encodeURIComponent(token) : '');
    ws = new WebSocket(url);
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => { retry = 500; setLink(true); };
    ws.onclose = () => { setLink(false); setTimeout(connect, retry); retry = Math.min(retry * 2, 5000); };
    ws.onmessage = (ev) => {
      if (typeof ev.data !== 'string') return binary(ev.data);
      let m;
      try { m = JSON.parse(ev.data); } catch (e) { return; }
      handle(m);
    };
  }
  function send(obj) {
    if (!ws || ws.readyState !== WebSocket.OPEN) { addError('Not connected to the car yet.'); return false; }
    ws.send(JSON.stringify(obj));
    return true;
  }
  function setLink(on) {
    const l = $('link');
    l.textContent = on ? 'connected' : 'disconnected';
    l.className = 'link ' + (on ? 'on' : 'off');
  }

  // ------------------------------------------------------------ messages
  // A conversation id the page has not seen: the server behind it restarted
  // (an ignition cycle, an update). What was said stays on screen, marked as
  // earlier, and the new dialogue starts below it.
  function enterConversation(id) {
    if (!id || id === conversation) return;
    if (conversation !== null) {
      document.querySelectorAll('#dialogue > .msg:not(.earlier)').forEach((el) => el.classList.add('earlier'));
      const d = document.createElement('div');
      d.className = 'divider';
      d.textContent = 'The car restarted — new conversation';
      $('dialogue').appendChild(d);
      scroll();
    }
    conversation = id;
    seenTurns.clear();
  }

  function handle(m) {
    if (m.type === 'hello' || m.type === 'turn') enterConversation(m.conversation);
    switch (m.type) {
      case 'hello':
      case 'state':
        if (m.info) {
          $('mode').textContent = (m.info.mode === 'sim' ? 'SUMO ' : 'virtual vehicle, ') + (m.info.scenario || '') +
            (m.info.backend ? ' · ' + m.info.backend + ' backend' : '') + (m.memory ? ' · memory on' : '');
          if (m.info.units === 'metric') units.speed = 'km/h';
          $('unit1').textContent = $('unit2').textContent = units.speed;
          $('noframe').textContent = m.info.camera ? 'Waiting for the camera…' : 'No camera (virtual vehicle)';
        }
        if (m.type === 'hello') {
          myClient = m.client;
          (m.history || []).forEach((t) => addTurn(t, false));
        }
        if (m.speech) { serverSpeech = m.speech; setupMic(); }
        showTelemetry(m.telemetry, m.valid);
        setPending(m.pending);
        break;
      case 'telemetry':
        showTelemetry(m.telemetry, m.valid, m.error);
        setPending(m.pending);
        break;
      case 'sentence':
        addSentence(m.text);
        break;
      case 'listening':
        $('voice').textContent = 'Listening… (heard on board)';
        break;
      case 'heard':
        $('voice').textContent = m.text ? 'Heard: "' + m.text + '" (confidence ' + m.confidence.toFixed(2) + ')' : 'Nothing heard — hold the button while you speak.';
        break;
      case 'speech':
        speechFor = m;
        break;
      case 'turn':
        addTurn(m.trace, true);
        setPending(m.pending);
        break;
      case 'error':
        addError((m.error && m.error.message) || 'error');
        break;
      default:
        break;
    }
  }

  function fmtSpeed(mph) {
    if (mph === null || mph === undefined) return '–';
    return String(Math.round(units.speed === 'km/h' ? mph * 1.609344 : mph));
  }
  function showTelemetry(t, valid, err) {
    if (!t) {
      $('where').textContent = err ? 'Vehicle: ' + err.message : 'No telemetry';
      return;
    }
    $('speed').textContent = fmtSpeed(t.speed_mph);
    const set = t.set_speed_mph;
    $('setspeed').textContent = fmtSpeed(set);
    $('limit').textContent = t.speed_limit_mph === null || t.speed_limit_mph === undefined ? '–' : fmtSpeed(t.speed_limit_mph);
    flag($('acc'), set !== null && set !== undefined);
    flag($('lk'), !!t.lane_keeping);
    $('gap').textContent = t.gap !== undefined ? t.gap + ' / 4' : '–';
    $('where').textContent = (t.road_type || '') + (t.edge ? ' · ' + t.edge + ' @ ' + Math.round(t.pos_m || 0) + ' m' : '') +
      (valid === false ? ' · telemetry not valid' : '');
  }
  function flag(el, on) { el.textContent = on ? 'ON' : 'OFF'; el.className = 'value flag ' + (on ? 'on' : 'off'); }

  // Binary messages: camera JPEGs, or the WAV of a reply sentence ("RIFF"),
  // which comes right after its "speech" message.
  function binary(buf) {
    const b = new Uint8Array(buf, 0, Math.min(4, buf.byteLength));
    if (b.length === 4 && b[0] === 0x52 && b[1] === 0x49 && b[2] === 0x46 && b[3] === 0x46) {
      const m = speechFor;
      speechFor = null;
      // The page that asked plays the reply (every page for a turn from the API).
      if (m && (m.client === myClient || !m.client)) playWav(buf);
      return;
    }
    showFrame(new Blob([buf], { type: 'image/jpeg' }));
  }
  const playQueue = [];
  let playing = false;
  function playWav(buf) {
    if (muted) return;
    playQueue.push(URL.createObjectURL(new Blob([buf], { type: 'audio/wav' })));
    if (!playing) playNext();
  }
  function playNext() {
    const url = playQueue.shift();
    if (!url) { playing = false; return; }
    playing = true;
    const a = new Audio(url);
    const next = () => { URL.revokeObjectURL(url); playNext(); };
    a.onended = next;
    a.onerror = next;
    const p = a.play();
    if (p && p.catch) p.catch(next);
  }

  function showFrame(blob) {
    const url = URL.createObjectURL(blob);
    const img = $('frame');
    img.onload = () => { if (frameUrl && frameUrl !== url) URL.revokeObjectURL(frameUrl); frameUrl = url; };
    img.src = url;
    $('noframe').hidden = true;
  }

  // The server words the question from the ADAS function table.
  function describeCall(p) {
    return p.question || p.name + ' ' + JSON.stringify(p.arguments || {}) + '?';
  }
  function setPending(p) {
    pending = p || null;
    $('proposal').hidden = !pending;
    if (pending) $('proposal-text').textContent = describeCall(pending);
  }

  // ------------------------------------------------------------ dialogue
  function bubble(cls, text) {
    const d = document.createElement('div');
    d.className = 'msg ' + cls;
    const b = document.createElement('div');
    b.className = 'bubble';
    b.textContent = text;
    d.appendChild(b);
    $('dialogue').appendChild(d);
    return d;
  }
  function scroll() { const d = $('dialogue'); d.scrollTop = d.scrollHeight; }
  function addError(text) { bubble('err', text); scroll(); }

  // A reply streaming in: each sentence shown and spoken as it comes (the
  // server sends only sentences the guard has cleared); the turn's message
  // then replaces the live bubble and speaks only what was not said yet.
  let streaming = null;
  function addSentence(text) {
    if (!text) return;
    if (!streaming) streaming = { el: bubble('car live', ''), said: '' };
    streaming.said += (streaming.said ? ' ' : '') + text;
    streaming.el.firstChild.textContent = streaming.said;
    scroll();
    speak(text, true);
  }

  function addTurn(t, live) {
    if (!t || seenTurns.has(t.turn)) return;
    seenTurns.add(t.turn);
    let said = '';
    if (streaming) {
      said = streaming.said;
      streaming.el.remove();
      streaming = null;
    }
    bubble('you', t.utterance);
    const car = bubble('car', t.response);
    car.dataset.turn = t.turn;
    const tr = document.createElement('div');
    tr.className = 'trace';
    const mods = Object.entries(t.modules || {}).map(([name, m]) =>
      name + ' ' + (m.ms < 10 ? m.ms.toFixed(1) : Math.round(m.ms)) + ' ms' +
      (m.tokens_in || m.tokens_out ? ' ' + m.tokens_in + '→' + m.tokens_out + ' tok' : ''));
    tr.textContent = '#' + t.turn + ' ' + (t.service || '') + ' · ' + mods.join(' · ');
    const ctx = t.context || {};
    if (ctx.scene_read && ctx.scene_source) {
      // Where this turn's view of the road came from.
      const s = document.createElement('div');
      s.className = 'scene';
      s.textContent = 'scene: ' + ({ vision: 'read from the camera', memory: 'from memory (vision skipped)' }[ctx.scene_source] || 'given by the vehicle');
      tr.appendChild(s);
    }
    if (t.command) {
      const c = document.createElement('div');
      c.textContent = 'command: ' + t.command.name + ' ' + JSON.stringify(t.command.arguments) + (t.command.ok ? ' applied' : ' failed: ' + t.command.error);
      tr.appendChild(c);
    }
    const mem = (t.context && t.context.memory) || [];
    const hit = mem.find((h) => h.same_place && h.same_conditions && h.decision) || mem[0];
    if (hit) {
      const m = document.createElement('div');
      m.className = 'mem';
      m.textContent = 'memory: scene ' + hit.scene_id + ' (similarity ' + hit.similarity + ', ' + hit.weather +
        (hit.decision ? ', you ' + hit.decision + (hit.confirmed_speed_mph != null ? ' ' + fmtSpeed(hit.confirmed_speed_mph) + ' ' + units.speed : '') : '') +
        (hit.when ? ', ' + hit.when : '') + ')';
      tr.appendChild(m);
    }
    car.appendChild(tr);
    scroll();
    if (live) {
      if (said && t.response.startsWith(said)) speak(t.response.slice(said.length).trim(), true);
      else speak(t.response);
    }
  }

  // ------------------------------------------------------------ voice
  function speak(text, queued) {
    // On-board speech: the server's WAVs are played instead (playWav).
    if (serverSpeech.speaks === 'onboard') return;
    if (muted || !('speechSynthesis' in window) || !text) return;
    try {
      if (!queued) window.speechSynthesis.cancel();
      window.speechSynthesis.speak(new SpeechSynthesisUtterance(text));
    } catch (e) { /* no voice: the text is on screen */ }
  }
  function showMute() {
    $('mute').textContent = muted ? 'Voice off' : 'Voice on';
    $('mute').setAttribute('aria-pressed', muted ? 'true' : 'false');
  }
  $('mute').onclick = () => {
    muted = !muted;
    localStorage.setItem('scadas.muted', muted ? '1' : '0');
    if (muted && 'speechSynthesis' in window) window.speechSynthesis.cancel();
    showMute();
  };
  showMute();

  const Recognition = window.SpeechRecognition || window.webkitSpeechRecognition;
  const mic = $('mic');
  // Push-to-talk heard on board: the microphone through an AudioWorklet at
  // 16 kHz, streamed as 16-bit PCM between audio_start and audio_end. No
  // audio leaves the car; the Web Speech API (which sends it to a cloud
  // service in Chromium) is only the fallback for a server that cannot listen.
  let capture = null;  // {ctx, stream, node} while the button is held
  async function startTalk(ev) {
    ev.preventDefault();
    if (capture) return;
    capture = {};
    const c = capture;
    try {
      // The raw microphone: the browser's echo cancelling, noise suppression
      // and gain control reshape speech in ways the recogniser was not trained on.
      c.stream = await navigator.mediaDevices.getUserMedia({ audio: { channelCount: 1, echoCancellation: false, noiseSuppression: false, autoGainControl: false } });
      c.ctx = new AudioContext({ sampleRate: 16000 });
      await c.ctx.audioWorklet.addModule('mic-worklet.js');
      c.node = new AudioWorkletNode(c.ctx, 'mic-capture');
      c.node.port.onmessage = (e) => {
        if (e.data === 'flushed') return finishTalk(c);
        if (ws && ws.readyState === WebSocket.OPEN) ws.send(e.data);
      };
      if (!send({ type: 'audio_start', id: nextId++ })) throw new Error('not connected');
      c.ctx.createMediaStreamSource(c.stream).connect(c.node);
      mic.classList.add('listening');
      if (c.released) stopTalk();
    } catch (e) {
      $('voice').textContent = 'Microphone: ' + (e.message || e.name || e);
      release(c);
      capture = null;
    }
  }
  function stopTalk() {
    const c = capture;
    if (!c) return;
    if (!c.node) { c.released = true; return; }  // still starting: stop when it has
    c.node.port.postMessage('flush');  // the last samples, then audio_end
  }
  function finishTalk(c) {
    send({ type: 'audio_end', id: nextId++ });
    $('voice').textContent = 'Recognising…';
    release(c);
    capture = null;
  }
  function release(c) {
    mic.classList.remove('listening');
    if (c.stream) c.stream.getTracks().forEach((t) => t.stop());
    if (c.ctx) c.ctx.close();
  }
  let micReady = false;
  function setupMic() {
    if (micReady || !serverSpeech.listens || !navigator.mediaDevices || !window.AudioWorkletNode) return;
    micReady = true;
    mic.disabled = false;
    mic.onpointerdown = startTalk;
    mic.onpointerup = stopTalk;
    mic.onpointerleave = stopTalk;
    $('voice').textContent = 'Hold the microphone to talk (heard on board).';
    $('voice').dataset.state = 'onboard';
  }
  if (!Recognition) {
    mic.disabled = true;
    $('voice').textContent = 'Voice input is unavailable in this browser — type instead.';
    $('voice').dataset.state = 'unavailable';
  } else {
    let rec = null;
    const start = (ev) => {
      ev.preventDefault();
      if (rec) return;
      rec = new Recognition();
      rec.lang = navigator.language || 'en-US';
      rec.interimResults = true;
      rec.onresult = (e) => {
        let text = '';
        for (let i = 0; i < e.results.length; i++) text += e.results[i][0].transcript;
        $('text').value = text;
        if (e.results[e.results.length - 1].isFinal) submit();
      };
      rec.onerror = (e) => { $('voice').textContent = 'Voice: ' + e.error; };
      rec.onend = () => { mic.classList.remove('listening'); rec = null; };
      mic.classList.add('listening');
      $('voice').textContent = 'Listening…';
      rec.start();
    };
    const stop = () => { if (rec) rec.stop(); };
    mic.onpointerdown = start;
    mic.onpointerup = stop;
    mic.onpointerleave = stop;
    $('voice').textContent = 'Hold the microphone to talk.';
    $('voice').dataset.state = 'available';
  }

  // ------------------------------------------------------------ input
  let nextId = 1;
  function submit() {
    const text = $('text').value.trim();
    if (!text) return;
    if (send({ type: 'utterance', text: text, id: nextId++ })) $('text').value = '';
  }
  $('ask').addEventListener('submit', (e) => { e.preventDefault(); submit(); });
  $('confirm').onclick = () => { if (pending) send({ type: 'confirm', turn: pending.turn, id: nextId++ }); };
  $('cancel').onclick = () => { if (pending) send({ type: 'cancel', turn: pending.turn, id: nextId++ }); };

  connect();
})();
