(() => {
  'use strict';
  const errors = [];
  const note = (m) => {
    errors.push(String(m));
    if (document.body) document.body.dataset.errors = errors.join(' | ').slice(0, 4000);
  };
  window.onerror = (msg, src, line, col) => { note(msg + ' (line ' + line + ':' + col + ')'); };
  window.addEventListener('error', (e) => {
    if (e.target && e.target !== window) note('failed to load ' + (e.target.src || e.target.href || e.target.tagName));
  }, true);
  window.addEventListener('unhandledrejection', (e) => { note('unhandled rejection: ' + (e.reason && e.reason.message || e.reason)); });
  document.addEventListener('securitypolicyviolation', (e) => { note('blocked by CSP: ' + e.blockedURI); });
  const consoleError = console.error.bind(console);
  console.error = (...args) => { note('console.error: ' + args.join(' ')); consoleError(...args); };
})();
